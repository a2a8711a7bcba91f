#!/bin/bash
# The refusals and small outputs of `response`, `simulate` and `optimize`
# whose checks moved from the command line into the library's requests
# (growth::response::ResponseRequest, multipass::RunFlags,
# optimize::request::PolicyRequest) of two builds of the program, compared
# byte for byte (stdout, stderr, exit status and every file written) with
# cmp. The paths of growth, sweep, optimize and site are
# scripts/compare-sources.sh's.
#
#   scripts/compare-front-end.sh OLD_BIN NEW_BIN [DIR]   (from the repository root)
#
# Exit status 0 when every file is identical, 1 otherwise (the differing
# files listed).
. "$(dirname "$0")/compare-lib.sh"
compare_args target/compare-front-end "$@"
run() {
start_run "$1" "$2"
$B model --preset table1 --format toml > table1.toml
$B model --physical $E/track-60e1-physical.toml --fmin 20 --fmax 3000 --format toml > track-fit.toml
T=$E/track-60e1-physical.toml; L=$E/table1-physical.toml; BOGIE=$E/train-bogie.toml
# response
c response --model table1.toml --points 50 --format json
c response --model table1.toml --points 7 --fmin 100 --fmax 700 --format csv --speed-ratio 0.9
c response --model table1.toml --points 5 --independent-modes
c response --physical $T --points 12 --fmin 100 --fmax 1200
c response --physical $T --points 9 --fmin 100 --fmax 900 --contact-filter none --format csv
c response --physical $T --train $BOGIE --points 8 --fmin 100 --fmax 800
c response --physical $L --points 6
c response --model track-fit.toml --points 6 --fmin 100 --fmax 600
c response --model table1.toml --speed-ratio 0
c response --model table1.toml --speed-ratio nan
c response --model table1.toml --fmin -1
c response --model table1.toml --fmin 10 --fmax 5
c response --model table1.toml --points 0
c response --model table1.toml --points 1
c response --model table1.toml --fmin 100 --fmax 100 --points 5
c response --model table1.toml --fmin 100 --fmax 100 --points 1
c response --model track-fit.toml --fmin 10
c response --model track-fit.toml --fmin 100 --fmax 2900 --speed-ratio 1.2
c response --model track-fit.toml --independent-modes
c response --physical $T --independent-modes
c response --model table1.toml --train $BOGIE
c response --physical $L --train $BOGIE
c response --physical $L --contact-filter none
c response --model table1.toml --contact-filter none
c response --model table1.toml --points 1e7 --max-memory 0.0001
c response --physical $T --train $BOGIE --points 100000 --max-memory 0.001
# simulate
P="--model table1.toml --profile bump --length 0.2 --dx 1e-3"
c simulate $P --passes 20 --dist normal --std 0.05 --seed 3 --out o1.csv --summary s1.json --peak-band 250,350 --peak-every 5 --snapshots 0,10
c simulate $P --passes 20000 --acceleration 1000 --speed-ratio 1.05 --out o2.csv --summary s2.json
c simulate $P --passes 12 --dist uniform --width95 0.1 --out o3.csv
c simulate $P --passes 10 --out o4.csv
c simulate $P --passes 10 --acceleration 0.5 --out x.csv
c simulate $P --passes 10 --acceleration inf --out x.csv
c simulate $P --passes 10 --peak-band 350,250 --out x.csv
c simulate $P --passes 10 --peak-band 350 --out x.csv
c simulate $P --passes 10 --peak-band 250,350 --peak-every 0 --out x.csv
c simulate $P --passes 10 --checkpoint c.ck --checkpoint-seconds 0 --out x.csv
c simulate $P --passes 10001 --acceleration 1000 --out x.csv
c simulate $P --passes 10 --acceleration 1000 --out x.csv
c simulate $P --passes 0 --out x.csv
c simulate $P --out x.csv
c simulate $P --passes 10 --speed-ratio -1 --out x.csv
c simulate $P --passes 10 --speed-ratio 0 --out x.csv
c simulate $P --passes 10 --dist normal --out x.csv
c simulate $P --passes 10 --dist uniform --std 0.6 --out x.csv
c simulate $P --passes 10 --dist normal --width95 -1 --out x.csv
c simulate $P --passes 10 --snapshots 100 --out x.csv
c simulate $P --passes 10 --acceleration 0.5 --amplitude 1e-6 --out x.csv
c simulate --model table1.toml --profile sine --amplitude 1e-6 --passes 10 --acceleration 2 --out x.csv
c simulate --physical $T --contact hertz --contact-filter none --profile bump --length 0.2 --dx 1e-3 --passes 10001 --out x.csv
c simulate --physical $T --contact hertz --contact-filter none --profile bump --length 0.2 --dx 1e-3 --out x.csv
c simulate $P --passes 100000000 --max-memory 0.0001 --out x.csv
c simulate $P --passes 10 --amplitude 1e-6 --out x.csv
c simulate --model table1.toml --profile sine --height 1e-6 --passes 10 --out x.csv
c simulate --model table1.toml --profile step --roughness-seed 3 --passes 10 --out x.csv
c simulate --model table1.toml --profile roughness --bump-length 1e-3 --passes 10 --out x.csv
c simulate --model table1.toml --profile roughness --passes 10 --out x.csv
c simulate --model table1.toml --passes 10 --out x.csv
c simulate --model track-fit.toml --profile bump --length 0.2 --dx 1e-3 --passes 10 --out x.csv
c simulate --model track-fit.toml --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 10 --out f1.csv
c simulate --model track-fit.toml --profile sine --length 0.2 --dx 1e-3 --passes 10 --out f2.csv --summary f2.json
MV="--physical $T --moving --contact-filter none --profile sine --wavelength 0.05 --amplitude 1e-6 --length 0.9 --dx 0.001"
c simulate $MV --passes 3 --dist normal --std 0.03 --seed 2 --out m1.csv --summary m1.json
c simulate $MV --passes 3 --dist normal --std 0.03 --out m2.csv --max-memory 0.0000001
c simulate $MV --passes 30000 --out m3.csv --max-memory 0.1
c simulate $MV --passes 3 --acceleration 10 --out m4.csv
# analytic
printf '1.0\n1.05\n0.95\n' > speeds.txt
A="analytic --model table1.toml --speeds-file speeds.txt"
c $A --profile bump --length 0.05 --dx 0.001
c $A --profile sine --wavelength 0.04 --amplitude 2e-9 --x 0.01,0.02,0.03 --format csv
c $A --profile impulse --x 0.01,0.02
c $A --profile step --length 0.02 --dx 0.001 --bump-length 0.01
c $A --profile bump --length 0.02 --dx 0.001 --wavelength 0.01
c $A --profile sine --length 0.02 --dx 0.001 --position 0.01
c $A --profile step --length 0.02 --dx 0.001 --amplitude inf
c $A --profile sine --length 0.02 --dx 0.001 --wavelength 0
c $A --profile bump --length 0.02 --dx 0.001 --bump-length -1
c $A --profile bump --length 0.02 --dx 0.001 --position nan
c $A --profile bump --length -1 --dx 0.001
c $A --profile bump --length 1 --dx 0
c $A --profile bump --length 1e3 --dx 1e-6
# optimize
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 0.95
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --fmax 250
c optimize --model table1.toml --min-ratio 0.5 --max-ratio 1.5 --speed-precision 1e-9
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --max-std 1e-9
c optimize --model track-fit.toml --min-ratio 0.9 --max-ratio 1.1 --robust-damping 0.5,2
c optimize --model table1.toml --min-ratio 0.95 --max-ratio 1.05 --atoms 41 --fmin 250 --fmax 350 --plot p.svg
c optimize --physical $T --min-ratio 0.9 --max-ratio 1.1 --fmax 10
c optimize --physical $T --min-ratio 0.9 --max-ratio 1.1 --tolerance 2
c optimize --physical $T --min-ratio 0.9 --max-ratio 1.1 --train $E/missing-train.toml
c optimize --physical $T --min-ratio 0.9 --max-ratio 1.1 --plot p.png --train $BOGIE
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --atoms 5000 --max-memory 0.00001
cd "$R"
}
run "$OLD" "$DIR/old"
run "$NEW" "$DIR/new"
compare_dirs
