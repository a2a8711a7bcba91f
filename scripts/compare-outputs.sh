#!/usr/bin/env bash
# compare-outputs.sh: checks that a change leaves every output of the
# command line unchanged (issue 21: "the paper's CSVs and the outputs of the
# README tour are byte-identical before and after").
#
# Usage: scripts/compare-outputs.sh [--keep DIR] [--quick] [--no-paper]
#                                   BASE_REV [CANDIDATE_REV | --worktree]
#
# Builds `corrugation` (cargo build --release --bin corrugation, at the
# workspace root, so the root-package and the workspace layouts both work)
# at BASE_REV in a temporary git worktree (removed after) and at the
# candidate (default --worktree: the current working tree, uncommitted
# changes included). Then, with each binary, in a folder of its own holding
# a copy of that revision's examples/:
#   * `corrugation paper --out paper` (every figure's CSV and the report);
#   * every command of the README tour: each line of the candidate README's
#     ```sh blocks that runs the binary (`$B ...`, `corrugation ...`,
#     `cargo run --release -- ...`), with the setup lines between them
#     (mkdir, cd, variables, printf), in order, in one shell; stdout and the
#     exit status of each line go to captures/tour-NN.{stdout,rc}. A line
#     that names an examples/ file absent at BASE is skipped for both; the
#     README's `paper` line is covered by the paper run, `cargo build` by
#     the build.
# Then diffs the two trees byte for byte: every CSV, JSON, Markdown, TOML
# and text output, each stdout and exit status. PNG, SVG and HTML (fonts,
# rasterisation) and each command's stderr (progress, timings) are reported
# apart and do not count as a difference. Wall-clock timings are the one
# thing masked: the `time: ...` rows of report.md (and report.html) and the
# `fit_seconds` key of a JSON file; a file that differs only there is
# reported as such.
# Prints a summary; exits 0 when everything compared is identical, 1 on a
# difference, 2 on a usage or build error.
#
# Options:
#   --keep DIR   keep the outputs in DIR (created; must be empty or absent):
#                DIR/base, DIR/candidate, DIR/tour-commands.txt
#   --quick      `paper --quick` (the coarse CI variant: 5 s, not 30)
#   --no-paper   the README tour only
# Environment:
#   COMPARE_TARGET_ROOT  where each revision's cargo target folder lives
#                        (default <repo>/target/compare): <root>/<rev-short>
#                        for a revision, <root>/worktree for the working
#                        tree. A revision whose binary is there, with its
#                        full hash in <root>/<rev-short>/compare-stamp, is
#                        not built again.
#   COMPARE_SEED_TARGET  a cargo target folder (one with a release build)
#                        that a new target folder starts as a copy of, so
#                        that the dependencies are not compiled again.
set -euo pipefail

usage() {
    sed -n '6,7p' "$0" | sed 's/^# //' >&2
    exit 2
}
die() {
    echo "compare-outputs: $*" >&2
    exit 2
}

KEEP="" QUICK=0 PAPER=1 POSITIONAL=()
while (($#)); do
    case "$1" in
    --keep)
        (($# >= 2)) || die "--keep needs a folder"
        KEEP=$2
        shift 2
        ;;
    --quick) QUICK=1 && shift ;;
    --no-paper) PAPER=0 && shift ;;
    -h | --help) usage ;;
    --worktree) POSITIONAL+=("$1") && shift ;;
    -*) die "unknown option $1" ;;
    *) POSITIONAL+=("$1") && shift ;;
    esac
done
((${#POSITIONAL[@]} >= 1 && ${#POSITIONAL[@]} <= 2)) || usage
BASE_ARG=${POSITIONAL[0]}
CAND_ARG=${POSITIONAL[1]:---worktree}

REPO=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
cd "$REPO"
TARGET_ROOT=${COMPARE_TARGET_ROOT:-$REPO/target/compare}
mkdir -p "$TARGET_ROOT"
TARGET_ROOT=$(cd "$TARGET_ROOT" && pwd)

resolve() { # REV -> full hash
    git rev-parse --verify --quiet "$1^{commit}" || die "$1: not a revision of $REPO"
}
[[ $BASE_ARG != --worktree ]] || die "BASE_REV must be a revision"
BASE=$(resolve "$BASE_ARG")
CAND=worktree
[[ $CAND_ARG == --worktree ]] || CAND=$(resolve "$CAND_ARG")

if [[ -n $KEEP ]]; then
    mkdir -p "$KEEP"
    [[ -z $(ls -A "$KEEP") ]] || die "--keep $KEEP: the folder is not empty"
    OUT=$(cd "$KEEP" && pwd)
else
    OUT=$(mktemp -d "${TMPDIR:-/tmp}/compare-outputs.XXXXXX")
fi
SRC_TMP=""
cleanup() {
    if [[ -n $SRC_TMP && -d $SRC_TMP ]]; then
        git -C "$REPO" worktree remove --force "$SRC_TMP" >/dev/null 2>&1 || true
        rm -rf "$SRC_TMP"
        git -C "$REPO" worktree prune
    fi
    [[ -n $KEEP ]] || rm -rf "$OUT"
}
trap cleanup EXIT

short() { git rev-parse --short=7 "$1"; }
label_of() { [[ $1 == worktree ]] && echo "the working tree" || echo "$(short "$1")"; }
now() { date +%s; }

# seed DIR: a new target folder starts as a copy of $COMPARE_SEED_TARGET.
seed() {
    if [[ -n ${COMPARE_SEED_TARGET:-} && ! -e $1 ]]; then
        echo "  seeding $1 from $COMPARE_SEED_TARGET" >&2
        cp -a "$COMPARE_SEED_TARGET" "$1"
        rm -f "$1/compare-stamp"
    fi
}

# build REV|worktree: sets BIN to the binary's path; builds only when needed.
build() {
    local rev=$1 dir started
    started=$(now)
    if [[ $rev == worktree ]]; then
        dir=$TARGET_ROOT/worktree
        seed "$dir"
        CARGO_TARGET_DIR=$dir cargo build --release --bin corrugation --quiet >&2 ||
            die "the build of the working tree failed"
    else
        dir=$TARGET_ROOT/$(short "$rev")
        if [[ -x $dir/release/corrugation && $(cat "$dir/compare-stamp" 2>/dev/null) == "$rev" ]]; then
            echo "  $(short "$rev"): reusing $dir/release/corrugation" >&2
            BIN=$dir/release/corrugation
            return
        fi
        seed "$dir"
        SRC_TMP=$(mktemp -d "${TMPDIR:-/tmp}/compare-src.XXXXXX")
        rmdir "$SRC_TMP"
        git -C "$REPO" worktree add --detach --quiet "$SRC_TMP" "$rev" >&2
        (cd "$SRC_TMP" && CARGO_TARGET_DIR=$dir cargo build --release --bin corrugation --quiet >&2) ||
            die "the build of $(short "$rev") failed"
        git -C "$REPO" worktree remove --force "$SRC_TMP"
        SRC_TMP=""
        echo "$rev" >"$dir/compare-stamp"
    fi
    echo "  $(label_of "$rev"): built in $(($(now) - started)) s" >&2
    BIN=$dir/release/corrugation
}

# readme REV|worktree: the README's text at that revision.
readme() {
    if [[ $1 == worktree ]]; then cat "$REPO/README.md"; else git -C "$REPO" show "$1:README.md"; fi
}

# examples REV|worktree DEST: a copy of that revision's examples/ in DEST.
examples() {
    if [[ $1 == worktree ]]; then
        cp -R "$REPO/examples" "$2/"
    else
        git -C "$REPO" archive "$1" examples | tar -x -C "$2"
    fi
}

# tour_commands: the candidate README's tour, one joined shell line each,
# prefixed by "run " or "skip <reason>: ".
tour_commands() {
    readme "$CAND" | awk '
        /^```sh[[:space:]]*$/ { inblock = 1; n = 0; binary = 0; next }
        inblock && /^```/ {
            inblock = 0
            if (binary) for (i = 1; i <= n; i++) print lines[i]
            next
        }
        inblock {
            line = (pending == "" ? $0 : pending " " $0)
            if (line ~ /\\[[:space:]]*$/) { sub(/\\[[:space:]]*$/, "", line); pending = line; next }
            pending = ""
            sub(/^[[:space:]]+/, "", line)
            if (line == "" || line ~ /^#/) next
            if (line ~ /^(\$B|\$\{B\}|corrugation|cargo run)([[:space:]]|$)/) binary = 1
            lines[++n] = line
        }'
}

# classify LINE: "run LINE" or "skip REASON: LINE", against the base's examples.
classify() {
    local line=$1 cmd path
    cmd=$line
    case "$line" in
    "cargo build"*) echo "skip built by this script: $line" && return ;;
    "cargo run --release -- "*) cmd="\"\$CORRUGATION_BIN\" ${line#cargo run --release -- }" ;;
    "cargo run -- "*) cmd="\"\$CORRUGATION_BIN\" ${line#cargo run -- }" ;;
    "corrugation "*) cmd="\"\$CORRUGATION_BIN\" ${line#corrugation }" ;;
    "B="*) cmd="B=\"\$CORRUGATION_BIN\"" ;;
    esac
    case "$cmd" in
    '"$CORRUGATION_BIN" paper'* | '$B paper'* | '${B} paper'*)
        echo "skip covered by the paper run: $line" && return
        ;;
    esac
    for path in $(grep -oE '(\$E|\$\{E\}|(\.\./)?examples)/[A-Za-z0-9._/-]+' <<<"$line" || true); do
        path=examples/${path#*/}
        if [[ ! -e $OUT/base/$path ]]; then
            echo "skip $path is absent at $(short "$BASE"): $line" && return
        fi
    done
    echo "run $cmd"
}

# run_all LABEL BINARY: the paper and the tour with BINARY in $OUT/LABEL.
run_all() {
    local label=$1 bin=$2 work=$OUT/$1 started rc
    mkdir -p "$work/captures"
    if ((PAPER)); then
        started=$(now)
        local args=(paper --out paper)
        ((QUICK)) && args+=(--quick)
        rc=0
        (cd "$work" && "$bin" "${args[@]}" >captures/paper.stdout 2>captures/paper.stderr </dev/null) || rc=$?
        echo "$rc" >"$work/captures/paper.rc"
        echo "  $label: paper exit $rc in $(($(now) - started)) s" >&2
    fi
    started=$(now)
    (
        # The README's lines run as a reader's shell runs them: no -e, -u.
        set +euo pipefail
        cd "$work" || exit 2
        export CORRUGATION_BIN=$bin
        _co_caps=$work/captures _co_n=0
        while IFS= read -r -u 3 _co_entry; do
            _co_n=$((_co_n + 1))
            printf -v _co_id 'tour-%02d' "$_co_n"
            [[ ${_co_entry%% *} == run ]] || continue
            eval "${_co_entry#* }" >"$_co_caps/$_co_id.stdout" 2>"$_co_caps/$_co_id.stderr" </dev/null
            echo "$?" >"$_co_caps/$_co_id.rc"
        done 3<"$OUT/tour-commands.txt"
    )
    echo "  $label: tour in $(($(now) - started)) s" >&2
}

# mask FILE: the file with its wall-clock timings replaced by <time>: the
# `| time: STAGE | 1.23 s |` rows of report.md, their <td> cells in
# report.html, and the value of a JSON `fit_seconds` key.
mask() {
    sed -E -e 's/^(\| time: [^|]*\| ).*( \|)$/\1<time>\2/' \
        -e 's|(<td>time: [^<]*</td><td>)[^<]*|\1<time>|g' \
        -e 's/("fit_seconds": *)[-+0-9.eE]+/\1<time>/g' "$1"
}

# first_diff A B: the first differing line of two files (timings masked),
# both sides.
first_diff() {
    local n ma mb
    ma=$(mktemp) mb=$(mktemp)
    mask "$1" >"$ma"
    mask "$2" >"$mb"
    n=$(cmp "$ma" "$mb" 2>/dev/null | sed -nE 's/.*line ([0-9]+).*/\1/p')
    if [[ -z $n ]]; then
        echo "      (one file is a prefix of the other: $(wc -c <"$1") vs $(wc -c <"$2") bytes)"
    else
        echo "      line $n, base:      $(sed -n "${n}p" "$ma" | cut -c1-160)"
        echo "      line $n, candidate: $(sed -n "${n}p" "$mb" | cut -c1-160)"
    fi
    rm -f "$ma" "$mb"
}

# describe REL: the README line behind a capture, if it is one.
describe() {
    local n
    if [[ $1 =~ captures/tour-([0-9]+)\. ]]; then
        n=$((10#${BASH_REMATCH[1]}))
        echo "   [$(sed -n "${n}p" "$OUT/tour-commands.txt" | cut -d' ' -f2- | tr -s ' ' | cut -c1-110)]"
    fi
}

compare() {
    local same=0 masked=0 visual_same=0 stderr_same=0 rel a b
    local diffs=() masked_list=() visual_diff=() visual_masked=() stderr_diff=() key
    local -A kinds=()
    while IFS= read -r rel; do
        a=$OUT/base/$rel b=$OUT/candidate/$rel
        case "$rel" in
        *.png | *.svg | *.html)
            if [[ -f $a && -f $b ]] && cmp -s "$a" "$b"; then
                visual_same=$((visual_same + 1))
            elif [[ $rel == *.html && -f $a && -f $b ]] && cmp -s <(mask "$a") <(mask "$b"); then
                visual_masked+=("$rel")
            else visual_diff+=("$rel"); fi
            continue
            ;;
        *.stderr)
            if [[ -f $a && -f $b ]] && cmp -s "$a" "$b"; then
                stderr_same=$((stderr_same + 1))
            else stderr_diff+=("$rel"); fi
            continue
            ;;
        esac
        if [[ ! -f $a ]]; then
            diffs+=("$rel: only in the candidate$(describe "$rel")")
        elif [[ ! -f $b ]]; then
            diffs+=("$rel: only in the base$(describe "$rel")")
        elif cmp -s "$a" "$b"; then
            same=$((same + 1))
            key=.
            [[ $rel != */* ]] || key=${rel%%/*}
            key="$key ${rel##*.}"
            kinds[$key]=$((${kinds[$key]:-0} + 1))
        elif cmp -s <(mask "$a") <(mask "$b"); then
            masked=$((masked + 1)) && masked_list+=("$rel")
        else
            diffs+=("$rel$(describe "$rel")"$'\n'"$(first_diff "$a" "$b")")
        fi
    done < <({
        (cd "$OUT/base" && find . -type f ! -path './examples/*')
        (cd "$OUT/candidate" && find . -type f ! -path './examples/*')
    } | sed 's|^\./||' | sort -u)
    echo
    echo "compared byte for byte: $((same + masked + ${#diffs[@]})) files (CSV, JSON, Markdown, TOML, text, stdout, exit status)"
    echo "  identical: $same"
    for key in "${!kinds[@]}"; do echo "$key ${kinds[$key]}"; done | sort |
        awk '{ printf "    %-9s %-7s %4d\n", $1, $2, $3 }'
    ((masked == 0)) || echo "  identical apart from wall-clock timings (masked): $masked: ${masked_list[*]}"
    echo "  differing: ${#diffs[@]}"
    local d
    for d in "${diffs[@]}"; do echo "    $d"; done
    echo "not counted: PNG/SVG/HTML $visual_same identical, ${#visual_masked[@]} identical apart from timings${visual_masked[*]:+ (${visual_masked[*]})}, ${#visual_diff[@]} differing${visual_diff[*]:+: ${visual_diff[*]}}"
    echo "not counted: stderr $stderr_same identical, ${#stderr_diff[@]} differing${stderr_diff[*]:+: ${stderr_diff[*]}}"
    ((${#diffs[@]} == 0))
}

echo "compare-outputs: base $(short "$BASE"), candidate $(label_of "$CAND"); outputs in $OUT" >&2
build "$BASE"
BASE_BIN=$BIN
build "$CAND"
CAND_BIN=$BIN
mkdir -p "$OUT/base" "$OUT/candidate"
examples "$BASE" "$OUT/base"
examples "$CAND" "$OUT/candidate"
if ! diff -rq "$OUT/base/examples" "$OUT/candidate/examples" >/dev/null; then
    echo "  note: the examples differ between the two revisions (each runs its own):" >&2
    diff -rq "$OUT/base/examples" "$OUT/candidate/examples" | sed "s|$OUT/||g; s/^/    /" >&2 || true
fi
while IFS= read -r line; do classify "$line"; done < <(tour_commands) >"$OUT/tour-commands.txt"
echo "  tour: $(grep -c '^run ' "$OUT/tour-commands.txt" || true) lines to run; skipped:" >&2
grep '^skip ' "$OUT/tour-commands.txt" | sed 's/^skip /    /' >&2 || true
run_all base "$BASE_BIN"
run_all candidate "$CAND_BIN"
if compare; then
    echo "RESULT: identical"
else
    echo "RESULT: outputs differ"
    exit 1
fi
