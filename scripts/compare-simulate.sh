#!/bin/bash
# The outputs and refusals of `simulate` (a run stopped and resumed, its
# snapshots, spectrum and band peaks, the Hertz pass with its force CSV,
# the moving pass with its force and bay map, the sources of --model and
# --physical), of `model` on each source, and of the budget checks and
# source refusals whose code moved into corrugation_io (pass_source, work,
# checks) of two builds of the program, compared byte for byte (stdout,
# stderr, exit status and every file written) with cmp.
#
#   scripts/compare-simulate.sh OLD_BIN NEW_BIN [DIR]   (from the repository root)
#
# Exit status 0 when every file is identical, 1 otherwise (the differing
# files listed).
. "$(dirname "$0")/compare-lib.sh"
compare_args target/compare-simulate "$@"
run() {
start_run "$1" "$2"
$B model --preset table1 --format toml > table1.toml
$B model --physical $E/track-60e1-physical.toml --format toml > track-fit.toml
T=$E/track-60e1-physical.toml; L=$E/table1-physical.toml; BOGIE=$E/train-bogie.toml
# A track file whose filter is off, one with a measured receptance, one implausible.
sed 's/^contact_filter = "hertz".*/contact_filter = "none"/' $T > nofilter.toml
cp $E/track-measured-midspan.csv .
sed -n '1,/^\[track\]/p' $T > measured.toml
printf 'support = "measured"\nmeasured = "track-measured-midspan.csv"\n' >> measured.toml
sed 's/^wheel_load = .*/wheel_load = 6.6e6/' $L > heavy.toml
P="--model table1.toml --profile bump --length 0.2 --dx 1e-3"
# stopped and resumed; snapshots, spectrum, peaks
c simulate $P --passes 30 --checkpoint ck.bin --stop-after 10 --out r.csv --summary r.json
c simulate $P --passes 30 --checkpoint ck.bin --out r.csv --summary r.json --snapshots 0,20,30
c simulate $P --passes 30 --stop-after 10 --out r2.csv
c simulate $P --passes 30 --snapshots 0,5,30 --spectrum spec.csv --peak-band 250,350 --peak-out pk.csv --out s.csv --summary s.json
c simulate $P --passes 30 --peak-band 250,350 --out s2.csv
c simulate $P --passes 30 --snapshots 31 --out x.csv
c simulate $P --passes 30 --simd scalar --threads 1 --out t.csv
# the sources of a linear run
c simulate --physical $T --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 5 --out pt.csv --summary pt.json
c simulate --physical $L --profile bump --length 0.2 --dx 1e-3 --passes 5 --out pl.csv --summary pl.json
c simulate --physical heavy.toml --profile bump --length 0.2 --dx 1e-3 --passes 5 --out x.csv
c --allow-implausible simulate --physical heavy.toml --profile bump --length 0.2 --dx 1e-3 --passes 5 --out ph.csv --summary ph.json
c simulate $P --passes 5 --contact-filter hertz --out x.csv
c simulate --model track-fit.toml --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 5 --contact-filter none --out pf.csv --summary pf.json
c simulate --model track-fit.toml --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 5 --contact-filter hertz --out pg.csv
c simulate --physical $T --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 5 --max-memory 0.0000001 --out x.csv
# the Hertz pass
H="--contact hertz --profile bump --length 0.2 --dx 1e-3 --passes 5"
c simulate --physical $L $H --out h.csv --force-out hf.csv --summary h.json
HS="--contact hertz --profile sine --wavelength 0.05 --length 0.2 --dx 1e-3 --passes 5"
c simulate --physical $T $HS --contact-filter none --out ht.csv --force-out htf.csv --summary ht.json
c simulate --physical $T $H --out x.csv
c simulate --physical nofilter.toml $HS --out hn.csv --force-out hnf.csv
c simulate --physical $T $H --contact-filter hertz --out x.csv
c simulate --model table1.toml $H --out x.csv
c simulate --physical $L $H --snapshots 1 --out x.csv
c simulate --physical $L $H --max-memory 0.0000001 --out x.csv
c simulate $P --passes 5 --force-out x.csv --out y.csv
c --allow-implausible simulate --physical heavy.toml $H --out hh.csv --summary hh.json
# the moving pass
MV="--physical $T --moving --profile sine --wavelength 0.05 --amplitude 1e-6 --dx 0.001 --passes 2"
c simulate $MV --length 1.3 --contact-filter none --out m.csv --force-out mf.csv --bay-map bm.csv --summary m.json
c simulate $MV --length 1.3 --out mh.csv --force-out mhf.csv
c simulate $MV --length 0.9 --contact-filter none --bay-map x.csv --out y.csv
c simulate $MV --length 0.9 --contact-filter none --train $BOGIE --out mt.csv --force-out mtf.csv
c simulate $MV --length 0.9 --contact hertz --contact-filter none --out mc.csv
# four wheels, and twelve (three cars: more than the fused sweep's eight)
METRO=$E/train-metro-car.toml
sed 's/^cars = 1/cars = 3\ncar_length = 18.0/' $METRO > three-cars.toml
c simulate $MV --length 16 --contact-filter none --train $METRO --out m4.csv --force-out m4f.csv
c simulate $MV --length 16 --contact hertz --contact-filter none --train $METRO --out m4h.csv
c simulate $MV --length 4 --contact-filter none --train three-cars.toml --out m12.csv --force-out m12f.csv
# the causal ring's complex modes: one wheel, the bogie, the Hertz contact
sed 's/^rail = "60E1"/rail = "60E1"\ndamping = "causal"/' $T > causal.toml
MC="--physical causal.toml --moving --profile sine --wavelength 0.05 --amplitude 1e-6 --dx 0.001 --passes 2 --length 1.3 --contact-filter none"
c simulate $MC --out mk.csv --force-out mkf.csv --summary mk.json
c simulate $MC --train $BOGIE --out mkb.csv --force-out mkbf.csv
c simulate $MC --contact hertz --out mkh.csv
c simulate --physical nofilter.toml --moving --contact-filter hertz --profile sine --wavelength 0.05 --length 0.9 --dx 0.001 --passes 2 --out x.csv
c simulate --physical measured.toml --moving --profile sine --wavelength 0.05 --length 0.9 --dx 0.001 --passes 2 --out x.csv
c simulate --physical $T --moving --contact-filter none --profile bump --length 0.9 --dx 0.0001 --passes 2 --out x.csv
c simulate --physical $L --moving --profile sine --wavelength 0.05 --length 0.9 --dx 0.001 --passes 2 --out x.csv
c simulate --model table1.toml --moving --profile sine --length 0.9 --dx 0.001 --passes 2 --out x.csv
c simulate $MV --length 0.9 --threads 2 --out x.csv
c simulate $MV --length 0.9 --train missing.toml --out x.csv
c simulate $P --passes 5 --train $BOGIE --out x.csv
c simulate $P --passes 5 --bay-map b.csv --out x.csv
# model on each source; the fit's band
c model --physical $L --format json
c model --physical $T --format toml --tolerance 1e-2 --points 150
c model --physical $T --fmin 3000 --fmax 100
c model --physical $T --max-memory 0.0000001
c model --model table1.toml --format toml
c model --model table1.toml --fmin 10
c model --physical heavy.toml
c --allow-implausible model --physical heavy.toml --format json
# analytic's form of a fitted model; the work checks of the other commands
printf '1.0\n1.05\n0.95\n' > speeds.txt
c analytic --model track-fit.toml --speeds-file speeds.txt --profile sine --wavelength 0.05 --x 0.01,0.02
c analytic --model track-fit.toml --speeds-file speeds.txt --profile sine --wavelength 0.05 --x 0.01 --contact-filter none
c sweep --model table1.toml --dist normal --std-max 0.1 --points 1e7 --max-memory 0.0001
c sweep --physical $T --dist normal --std-max 0.1 --points 1e7 --max-memory 0.0001
c receptance --track $E/track-60e1-discrete.toml --fmin 10 --fmax 2000 --points 1e7 --max-memory 0.0001
c receptance --track $E/track-60e1-discrete.toml --fmin 10 --fmax 2000 --points 30 --summary rs.json --decay --format csv
c site --site $E/site/site.toml --max-memory 0.0000001
c site --site $E/site/track.toml --train $BOGIE --max-memory 0.0000001
sed 's/speed_kmh/speed_ms/' $E/site/speeds.csv > speeds-ms.csv
c site --site $E/site/site.toml --speeds-log speeds-ms.csv
c response --physical $L --train $BOGIE --points 5
c response --model table1.toml --train $BOGIE --contact-filter none --points 5
c optimize --physical $L --min-ratio 0.9 --max-ratio 1.1 --contact-filter none
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --contact-filter none --train $BOGIE
cd "$R"
}
run "$OLD" "$DIR/old"
run "$NEW" "$DIR/new"
compare_dirs
