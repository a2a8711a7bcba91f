#!/bin/bash
# The outputs of the commands whose file, report and drawing code moved
# from the command line into corrugation-io and corrugation-render (issue
# 21 item 3): `model` (the fit of a track and its TOML), `receptance` (the
# track file with its measured CSV, the table, the plot), the loaders of
# physical files, trains, speeds logs and speed-ratio files with their
# refusals and `--allow-implausible` warnings, `paper --quick` stopped and
# resumed from its stages, and every `--help`, of two builds of the
# program, compared byte for byte (stdout, stderr, exit status and every
# file written) with cmp. The README's tour is scripts/compare-sources.sh's
# and scripts/compare-front-end.sh's.
#
#   scripts/compare-others.sh OLD_BIN NEW_BIN [DIR]   (from the repository root)
#
# Exit status 0 when every file is identical, 1 otherwise (the differing
# files listed). The paper's report.md/report.html and its summary line
# hold run times, so they are left out; its CSVs, PNGs and SVGs are not.
. "$(dirname "$0")/compare-lib.sh"
compare_args target/compare-others "$@"
run() {
start_run "$1" "$2"
T=$E/track-60e1-physical.toml; D=$E/track-60e1-discrete.toml; M=$E/track-measured.toml
L=$E/table1-physical.toml; BOGIE=$E/train-bogie.toml
for s in "" paper response optimize site model growth sweep analytic receptance simulate; do c $s --help; done
# model
c model --preset table1
c model --preset table1 --format toml
c model --preset nope
c model --physical $L --format toml
c model --physical $L --fmin 20
c model --physical $T --fmin 20 --fmax 3000 --format toml
c model --physical $T --fmin 50 --fmax 2000 --points 150 --tolerance 1e-2 --max-order 30
c model --physical $T --fmin 3000 --fmax 20
c model --physical $T --points 1e9 --max-memory 0.001
c model --physical $T --fmin 20 --fmax 3000 --format toml --out fit.toml
c model --model fit.toml --format json
# receptance
c receptance --track $D --fmin 20 --fmax 3000 --points 60 --log
c receptance --track $D --fmin 20 --fmax 3000 --points 40 --log --format csv --position midspan
c receptance --track $D --fmin 20 --fmax 3000 --points 40 --log --plot r.png --compare sleeper,0.1 --summary s.json --decay
c receptance --track $D --fmin 20 --fmax 3000 --points 30 --distance 0.3 --plot r.svg --out r.json
c receptance --track $M --fmin 20 --fmax 3000 --points 50 --log --summary m.json --plot m.svg
c receptance --track $M --fmin 20 --fmax 3000 --points 50 --format csv
c receptance --track $M --fmin 1 --fmax 3000 --points 50
c receptance --track $M --fmin 20 --fmax 3000 --points 50 --distance 0.5
c receptance --track $M --fmin 20 --fmax 3000 --points 50 --position midspan
c receptance --track $M --fmin 20 --fmax 3000 --points 50 --summary d.json --decay
c receptance --track $D --fmin 20 --fmax 3000 --points 50 --compare midspan
c receptance --track $D --fmin 20 --fmax 3000 --points 50 --decay
c receptance --track $D --fmin 20 --fmax 3000 --points 1
c receptance --track $D --fmin 0 --fmax 3000 --points 5 --log
c receptance --track $D --fmin 20 --fmax 3000 --points 10 --position 99
printf 'support = "measured"\nmeasured = "none.csv"\n' > nocsv.toml
c receptance --track nocsv.toml --fmin 20 --fmax 3000 --points 5
printf 'frequency_hz,real,imag\n10,1e-9,x\n' > bad.csv; printf 'support = "measured"\nmeasured = "bad.csv"\n' > badcsv.toml
c receptance --track badcsv.toml --fmin 20 --fmax 3000 --points 5
c receptance --track $D --fmin 20 --fmax 3000 --points 5 --out $D
# the loaders: physical files, filters, trains, logs, ratio files
$B model --preset table1 --format toml > table1.toml
c response --physical $T --contact-filter hertz --points 5 --fmin 100 --fmax 500
c response --physical $T --train $BOGIE --points 5 --fmin 100 --fmax 500 --format csv
printf 'name = "x"\n[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = -1.0\n' > badtrain.toml
c response --physical $T --train badtrain.toml --points 5
c growth --physical $T --train badtrain.toml --dist normal --std 0.05
c growth --physical $T --train missing.toml --dist normal --std 0.05
c optimize --physical $T --train badtrain.toml --min-ratio 0.9 --max-ratio 1.1
sed 's/^wheel_load = .*/wheel_load = 6.2e5/' $T > implausible.toml
grep -q 'wheel_load = 6.2e5' implausible.toml || echo "no wheel_load in $T" >&2
cp $E/track-measured-midspan.csv . 2>/dev/null
c response --physical implausible.toml --points 5 --fmin 100 --fmax 500
c response --physical implausible.toml --points 5 --fmin 100 --fmax 500 --allow-implausible
c growth --physical implausible.toml --dist normal --std 0.05 --allow-implausible
printf 'speed_kmh\n72\n80\nfast\n' > badlog.csv; printf 'speed_kmh\n72\n80\n76\n' > log.csv
c growth --model table1.toml --dist empirical --speeds-log badlog.csv
c growth --model table1.toml --dist empirical --speeds-log log.csv
c growth --model table1.toml --dist empirical --speeds-log log.csv --speed-unit ms
printf '1.0\n0.9\nfast\n' > badratios.txt; printf '1.0\n9\n' > farratios.txt
c analytic --model table1.toml --speeds-file badratios.txt --profile bump --length 0.02 --dx 0.001
c analytic --model table1.toml --speeds-file farratios.txt --profile bump --length 0.02 --dx 0.001
c analytic --model table1.toml --speeds-file farratios.txt --profile bump --length 0.02 --dx 0.001 --allow-implausible
c analytic --model fit.toml --speeds-file log.csv --profile bump --length 0.02 --dx 0.001
c sweep --physical $T --dist normal --std-max 0.1 --points 3 --contact-filter none
c site --site $E/site/site.toml --out-dir siteout
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --robust-damping 2,1
c optimize --model table1.toml --min-ratio 0.9 --max-ratio 1.1 --robust-frequency 1
c site --site $E/site/site.toml --depth-band-mm 100,10
c simulate --model table1.toml --profile bump --length 0.2 --dx 1e-3 --passes 1_0 --out x.csv
c simulate --model table1.toml --profile bump --length 0.2 --dx 1e-3 --passes 1.5 --out x.csv
c paper --out p --seed -1
# paper --quick stopped after two stages, then resumed (its stage files kept)
CORRUGATION_PAPER_STOP_AFTER=2 "$B" paper --quick --out pq > stop.out 2> stop.err; echo $? > stop.rc
sed -E 's/\[ *[0-9.]+ s\]/[t]/' stop.err > stop.err.txt; rm stop.err
ls -a pq/.partial > partial.txt
"$B" paper --quick --out pq > resume.out 2> resume.err; echo $? > resume.rc
sed -E 's/\[ *[0-9.]+ s\]/[t]/; s/ in [0-9.]+ s;/ in t;/' resume.err | sort > resume.err.txt; rm resume.err
rm -f pq/report.md pq/report.html
ls -a pq > pq.txt
# The fit's run time is a time.
sed -i -E 's/"fit_seconds": [0-9.e+-]+/"fit_seconds": t/' *.out
cd "$R"
}
# Both programs under the one name, so that their --help and usage lines
# can be compared.
mkdir -p "$DIR/bin/old" "$DIR/bin/new"
cp "$OLD" "$DIR/bin/old/corrugation"; cp "$NEW" "$DIR/bin/new/corrugation"
run "$DIR/bin/old/corrugation" "$DIR/old"
run "$DIR/bin/new/corrugation" "$DIR/new"
compare_dirs
