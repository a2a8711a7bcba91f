#!/bin/bash
# The outputs of `growth`, `sweep`, `optimize` and `site` (the README's
# commands, and the paths beside them: a track with and without --train,
# --dist empirical --speeds-log, a fitted model with --fmin/--fmax, a
# measured receptance, the refusals of each source) of two builds of the
# program, compared byte for byte (stdout, stderr, exit status and every
# file written) with cmp.
#
#   scripts/compare-sources.sh OLD_BIN NEW_BIN [DIR]   (from the repository root)
#
# Exit status 0 when every file is identical, 1 otherwise (the differing
# files listed).
. "$(dirname "$0")/compare-lib.sh"
compare_args target/compare-outputs "$@"
# A physical file on the measured receptance of examples/ (one for both
# runs: the messages name its path).
mkdir -p "$DIR/data"
cp "$E/track-measured-midspan.csv" "$DIR/data/"
sed '/^\[track\]/,$d' "$E/track-60e1-physical.toml" > "$DIR/data/measured-physical.toml"
printf '[track]\nsupport = "measured"\nmeasured = "track-measured-midspan.csv"\n' >> "$DIR/data/measured-physical.toml"
M=$DIR/data/measured-physical.toml
run() {
start_run "$1" "$2"
$B model --preset table1 --format toml > table1.toml
$B model --physical $E/track-60e1-physical.toml --fmin 20 --fmax 3000 --format toml > track-fit.toml
c growth --model table1.toml --dist normal --std 0.05 --format json
c growth --model table1.toml --dist triangular --width95 0.2 --damping-scale 5 --format json
c growth --model table1.toml --dist triangular --lower 0.85 --mode 1.05 --upper 1.1 --format json
c growth --model table1.toml --dist truncated-normal --std 0.05 --lower 0.9 --upper 1.1 --format json
c sweep  --model table1.toml --dist uniform --std-max 0.1 --points 41 --format csv
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --format json
c optimize --physical $E/track-60e1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --format json
c growth --model track-fit.toml --dist normal --std 0.05 --format json
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --format json --plot policy.png
c site --site $E/site/site.toml --out-dir site-report
c site --site $E/site/track.toml --train $E/train-bogie.toml --out-dir site-train
c site --site $E/site/traffic.toml --out-dir site-traffic
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --train $E/train-bogie.toml --format json
c growth --physical $E/track-60e1-physical.toml --dist uniform --std 0.03 --format csv
c growth --model table1.toml --dist empirical --speeds-log $E/site/speeds.csv --format json
c growth --physical $E/track-60e1-physical.toml --dist empirical --speeds-log $E/site/speeds.csv --format json
c growth --physical $E/track-60e1-physical.toml --dist empirical --speeds-log $E/site/speeds.csv --train $E/train-bogie.toml --format json
c growth --model track-fit.toml --dist normal --std 0.05 --fmin 100 --fmax 1500 --format json
c growth --model track-fit.toml --dist normal --std 0.05 --fmin 100 --format json
c growth --physical $E/table1-physical.toml --dist normal --std 0.05 --format json
c growth --physical $M --dist normal --std 0.05 --format json
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --contact-filter none --fmin 50 --fmax 2000 --format json
c sweep --physical $E/track-60e1-physical.toml --dist normal --std-max 0.1 --points 5 --format json
c sweep --physical $E/track-60e1-physical.toml --dist uniform --width95-max 0.2 --points 4 --train $E/train-bogie.toml --format json
c sweep --model table1.toml --dist triangular --variance-max 0.004 --points 6 --damping-scale 2 --independent-modes --format json
c sweep --model track-fit.toml --dist normal --std-max 0.05 --points 4 --format json
c sweep --physical $E/table1-physical.toml --dist normal --std-max 0.05 --points 4 --format csv
c optimize --model track-fit.toml --min-ratio 0.95 --max-ratio 1.05 --format json
c optimize --physical $E/table1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --format json
c optimize --physical $E/track-60e1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --train $E/train-bogie.toml --fmin 100 --fmax 1500 --format json
c optimize --physical $E/track-60e1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --fmin 100 --format json
# refusals
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --damping-scale 2
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --independent-modes
c sweep --physical $E/track-60e1-physical.toml --dist normal --std-max 0.05 --damping-scale 2
c growth --model track-fit.toml --dist normal --std 0.05 --damping-scale 2
c growth --model track-fit.toml --dist normal --std 0.05 --independent-modes
c sweep --model track-fit.toml --dist normal --std-max 0.05 --damping-scale 2
c growth --model track-fit.toml --dist normal --std 0.05 --fmin 1
c growth --model track-fit.toml --dist normal --std 0.05 --fmax 1e6
c growth --model track-fit.toml --dist normal --std 0.05 --fmin 900 --fmax 500
c growth --model track-fit.toml --dist uniform --lower 0.2 --upper 1.8
c growth --model table1.toml --dist normal --std 0.05 --damping-scale 1e9
c growth --model table1.toml --dist normal --std 0.05 --damping-scale -1
c sweep --model table1.toml --dist normal --std-max 0.05 --damping-scale 1e-9
c growth --model table1.toml --dist normal --std 0.05 --train $E/train-bogie.toml
c growth --physical $E/table1-physical.toml --dist normal --std 0.05 --train $E/train-bogie.toml
c growth --model table1.toml --dist normal --std 0.05 --fmin 100
c growth --physical $E/table1-physical.toml --dist normal --std 0.05 --fmin 100
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --fmin -5
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --fmin 500 --fmax 100
c growth --physical $M --dist normal --std 0.05 --fmin 1
c growth --physical $M --dist normal --std 0.05 --fmax 1e5
c growth --physical $M --dist uniform --lower 0.2 --upper 1.8
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --train $E/train-bogie.toml --fmin -1
c sweep --physical $E/track-60e1-physical.toml --dist uniform --std-max 0.7 --points 3
c sweep --model table1.toml --dist uniform --std-max 0.7 --points 3
c sweep --physical $M --dist uniform --std-max 0.3 --points 3
c optimize --physical $E/track-60e1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --plot p.png
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --train $E/train-bogie.toml
c optimize --physical $E/table1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --train $E/train-bogie.toml
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --fmin 100
c optimize --physical $E/track-60e1-physical.toml --min-ratio 0.9 --max-ratio 1.1 --fmin -4
c optimize --physical $M --min-ratio 0.5 --max-ratio 1.9
c optimize --model table1.toml --contact-filter none --min-ratio 0.9 --max-ratio 1.1
c growth --physical $E/track-60e1-physical.toml --dist empirical
c sweep --physical $E/track-60e1-physical.toml --dist normal --std-max 0.05 --points 100000 --max-memory 0.00001
c optimize --physical $M --min-ratio 0.95 --max-ratio 1.05 --format json
c sweep --physical $M --dist normal --std-max 0.04 --points 3 --format json
c growth --physical $E/track-60e1-physical.toml --dist normal --std 0.05 --train $E/train-bogie.toml --fmin 1e5
c sweep --physical $E/track-60e1-physical.toml --dist normal --std-max 0.05 --points 3 --train $E/train-bogie.toml --fmax 10
c growth --model track-fit.toml --dist empirical --speeds-log $E/site/speeds.csv --fmax 1500 --format json
cd "$R"
}
run "$OLD" "$DIR/old"
run "$NEW" "$DIR/new"
compare_dirs
