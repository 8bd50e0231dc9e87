#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# compare-report.sh: synthetic + real-data sets -> `cuboid compare` -> docs/COMPARE.md and a PNG plot.
#
# Usage: scripts/compare-report.sh            (from anywhere; the lead reruns it at the end)
# Environment (all optional):
#   BUILD=build        build directory (configured with -DCUBOID_BUILD_PEERS=ON if needed)
#   OUT=$BUILD/compare-report   generated sets and raw JSON (never committed)
#   FRAMES=20  SEED=2026        frames per synthetic set and the synth seed
#   SCENES="easy medium hard distractors close far magnets"
#   RANGE=0.3:6                 the bricks the tables require (issue 5's working range, as
#                               `cuboid eval --range`); the distance plot uses every brick
#   REALDATA=<shared>/realdata  the real negatives (../shared/realdata beside the source tree,
#                               or $CUBOID_SHARED_DIR/realdata)
#   JOBS=2                      build parallelism (PCL is heavy: keep it low)
#   NO_BUILD=1                  use the binaries already in $BUILD
#   RUNS=3                      `cuboid compare` runs per set for the tables; each table is the
#                               run with the median speed ratio, and all runs' ratios are listed
#                               (medians on a shared VM drift by up to a third between runs)
#   REPEAT=3                    `cuboid compare --repeat`: each frame is processed this many
#                               times in a row by every approach and timed by the fastest run
#                               (time the VM's host takes counts as the process's CPU time)
#   NO_RUN=1                    only rewrite the report from the JSON already in $OUT
#   PYTHON=/usr/bin/python3     the interpreter with matplotlib
# Writes docs/COMPARE.md and docs/compare-distance.png (recall and centre error against
# distance for every approach, all synthetic sets pooled).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$BUILD/compare-report}
FRAMES=${FRAMES:-20}
SEED=${SEED:-2026}
SCENES=${SCENES:-"easy medium hard distractors close far magnets"}
RANGE=${RANGE:-0.3:6}
RUNS=${RUNS:-3}
REPEAT=${REPEAT:-3}
LOAD=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo unknown)
SHARED=${CUBOID_SHARED_DIR:-$ROOT/../shared}
REALDATA=${REALDATA:-$SHARED/realdata}
JOBS=${JOBS:-2}
DOC=$ROOT/docs/COMPARE.md
PNG=$ROOT/docs/compare-distance.png

# Step 1: the binaries. The peer needs OpenCV and PCL (scripts/setup-deps.sh peers).
if [[ -z "${NO_BUILD:-}" ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCUBOID_BUILD_PEERS=ON >/dev/null
  cmake --build "$BUILD" -j"$JOBS" --target cuboid
  cmake --build "$BUILD" -j"$JOBS" --target cuboid_peers ||
    echo "compare-report: cuboid_peers did not build; the tables will say the peer was not run" >&2
fi
CUBOID=$BUILD/src/app/cuboid
PEERS=$BUILD/bench/peers/cuboid_peers
[[ -x "$CUBOID" ]] || { echo "compare-report: $CUBOID missing (build it first)" >&2; exit 1; }
PEER_ARGS=(--no-peers)
[[ -x "$PEERS" ]] && PEER_ARGS=(--peers "$PEERS")

# Step 2: the plotting library, from Debian's packages when missing. Debian's python3 is
# the one python3-matplotlib installs into (a pyenv python3 on PATH would not see it).
PY=${PYTHON:-/usr/bin/python3}
[[ -x "$PY" ]] || PY=python3
if ! "$PY" -c 'import matplotlib' 2>/dev/null; then
  echo "compare-report: installing python3-matplotlib" >&2
  if [[ $(id -u) -eq 0 ]]; then apt-get install -y -q python3-matplotlib >/dev/null
  else sudo apt-get install -y -q python3-matplotlib >/dev/null; fi
fi

# Step 3: the synthetic sets (same seed -> same bytes) and one compare run per set.
mkdir -p "$OUT/sets"
SETS=()
for scene in $SCENES; do
  SETS+=("$scene")
  [[ -n "${NO_RUN:-}" ]] && continue
  "$CUBOID" synth --scene "$scene" --frames "$FRAMES" --seed "$SEED" --out "$OUT/sets/$scene" --force >&2
  echo "compare-report: comparing on $scene" >&2
  rm -f "$OUT/$scene".run*.json
  for ((run = 1; run <= RUNS; ++run)); do
    "$CUBOID" compare "$OUT/sets/$scene" "${PEER_ARGS[@]}" --range "$RANGE" --repeat "$REPEAT" --json > "$OUT/$scene.run$run.json" 2>"$OUT/$scene.log"
  done
  # Every brick, for the distance plot (the same detections; only the scoring differs).
  "$CUBOID" compare "$OUT/sets/$scene" "${PEER_ARGS[@]}" --json > "$OUT/$scene.all.json" 2>"$OUT/$scene.all.log"
done

# Step 4: the real recordings (negatives, no truth), all in one run.
REAL=()
if [[ -d "$REALDATA" ]]; then
  for d in "$REALDATA"/*/; do [[ -f "$d/camera.json" ]] && REAL+=("${d%/}"); done
fi
if [[ -n "${NO_RUN:-}" ]]; then
  :
elif [[ ${#REAL[@]} -gt 0 ]]; then
  echo "compare-report: comparing on ${#REAL[@]} real recordings" >&2
  rm -f "$OUT"/realdata.run*.json
  for ((run = 1; run <= RUNS; ++run)); do
    "$CUBOID" compare "${REAL[@]}" "${PEER_ARGS[@]}" --repeat "$REPEAT" --json > "$OUT/realdata.run$run.json" 2>"$OUT/realdata.log"
  done
else
  echo "compare-report: realdata not found at $REALDATA; the report will say so" >&2
  rm -f "$OUT"/realdata.run*.json
fi

# Step 5: markdown and plot.
"$PY" - "$OUT" "$DOC" "$PNG" "$FRAMES" "$SEED" "$REALDATA" "$RANGE" "$LOAD" "$RUNS" "$REPEAT" "${SETS[@]}" <<'PY'
import glob, json, os, subprocess, sys, datetime, platform
out, doc, png, frames, seed, realdata, rng, load_avg, runs, repeat = sys.argv[1:11]
sets = sys.argv[11:]
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

def load(name):
    p = os.path.join(out, name + ".json")
    return json.load(open(p)) if os.path.exists(p) else None

def ours_ratio(res):
    for a in res["approaches"]:
        if a["name"] == "ours":
            return a["speed_vs_peer"] or 0.0
    return 0.0

def load_runs(name):
    """The runs of one set, and the one with the median speed ratio (the table's)."""
    paths = sorted(glob.glob(os.path.join(out, name + ".run*.json")))
    results = [json.load(open(p)) for p in paths]
    if not results:
        return None, []
    ranked = sorted(results, key=ours_ratio)
    return ranked[(len(ranked) - 1) // 2], [ours_ratio(r) for r in results]

def runs_line(ratios):
    if len(ratios) < 2:
        return ""
    return "Speed vs peer in each of the %d runs: %s (the table is the median run).\n" % (
        len(ratios), ", ".join("%.1fx" % r for r in ratios))

def fmt(v, f="%.3f"):
    return "-" if v is None else f % v

def table(res):
    rows = ["| approach | frames | detections | false pos. | precision | recall | centre err (cm) | median ms | p99 ms | peak RSS (MiB) | speed vs peer |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for a in res["approaches"]:
        if not a["ran"]:
            rows.append("| %s | not run: %s | | | | | | | | | |" % (a["name"], a.get("error", "")))
            continue
        t = a["all"]
        dets = t["correct"] + t["drifted"] + t["false_positives"] + t["ignored"]
        err = None if t["mean_error_m"] is None else 100 * t["mean_error_m"]
        ratio = "n/a" if a["speed_vs_peer"] is None else "%.1fx" % a["speed_vs_peer"]
        rows.append("| %s | %d | %d | %d | %.3f | %.3f | %s | %.3f | %.3f | %.1f | %s |" % (
            a["name"], a["frames"], dets, t["false_positives"], t["precision"], t["recall"], fmt(err, "%.2f"),
            a["median_ms"], a["p99_ms"], a["mem_bytes"] / 2**20, ratio))
    return "\n".join(rows)

def by_name(res):
    return {a["name"]: a for a in res["approaches"]}

def verdict(res, negatives=False):
    a = by_name(res)
    ours, peer = a["ours"], a["peer"]
    if not peer["ran"]:
        return "peer not run: targets not checked"
    o, p = ours["all"], peer["all"]
    acc = o["precision"] >= p["precision"] and (negatives or o["recall"] >= p["recall"])
    speed = ours["speed_vs_peer"] or 0
    return "accuracy >= peer: **%s** (precision %.3f vs %.3f%s); median speed %.1fx: **%s** (target 20x)" % (
        "yes" if acc else "NO", o["precision"], p["precision"],
        "" if negatives else ", recall %.3f vs %.3f" % (o["recall"], p["recall"]),
        speed, "yes" if speed >= 20 else "NO")

try:
    commit = subprocess.check_output(["git", "-C", os.path.dirname(doc), "rev-parse", "--short", "HEAD"], text=True).strip()
except Exception:
    commit = "unknown"
lines = []
lines.append("# Comparison with other approaches (issue 8)\n")
lines.append("Generated by `scripts/compare-report.sh` on %s UTC, commit `%s`, %s with %d CPUs "
             "(load average %s when it started; %s compare runs a set, each table the run with the median speed ratio; "
             "each frame processed %s times by every approach, timed by the fastest). "
             "Synthetic sets: `cuboid synth --scene S --frames %s --seed %s`. Do not edit by hand: rerun the script.\n"
             % (datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"), commit, platform.machine(), os.cpu_count(),
                load_avg, runs, repeat, frames, seed))
lines.append("""## Approaches

- **ours**: the detector (`cuboid detect`): colour candidates verified by depth geometry, fixed memory.
- **color-only**: our colour stage alone; the centre is the rectangle-centre ray on the frame's ground
  raised by the class height (`src/detector/ablations.h`).
- **depth-only**: our geometry over the whole frame (planes, clusters, brick-top test per class), the
  colour read afterwards from the class map at the top's centre (`src/detector/ablations.h`).
- **peer**: `bench/peers/cuboid_peers`, the same fused method on OpenCV 4 (cvtColor/inRange/findContours/
  approxPolyDP/minAreaRect, region voting on masks) and PCL 1.13 (SACSegmentation plane RANSAC,
  EuclideanClusterExtraction, ConvexHull area), with the same thresholds read from the same `Config`.
  PCL takes one distance per call, so the depth-dependent inlier distance and cluster tolerance are
  evaluated at the ROI's mean depth; that is the one intended difference.

Scoring is RECORDING.md's (`eval::Score`): a match is the same colour within 0.10 m; precision counts
detections not matched to invisible bricks; the real recordings have no truth, so every detection
there is a false positive. The synthetic tables require the bricks at %s m from the camera
(`cuboid compare --range`, as `cuboid eval --range` for issue 5's targets); bricks outside count
as not visible, so a detection matching one is ignored and any other is a false positive. Our
detector confirms no top beyond 6.5 m (`geometry.maxConfirmRangeM`); the distance plot below
scores every brick, which shows what that costs against the peer beyond 6 m. `ms` is the process CPU time of each frame's processing (decoding
excluded), each approach on one core (the peer with `cv::setNumThreads(1)`); CPU time rather
than wall time because this machine was shared, which inflates long frames far more than short ones.
On this virtual machine, time the host takes from the process still counts as its CPU time and
comes in bursts that can double a 1 ms frame, so every approach processes each frame several
times in a row (`--repeat`, the output is the first run's) and the fastest run is its time.
`speed vs peer` = peer median ms / approach median ms, both from the same `cuboid compare` run.
Peak RSS is the child process's `ru_maxrss` (every approach runs in its own child; the peer's
includes the OpenCV/PCL libraries, ours the recording's frame buffers).
""" % rng)
lines.append("## Synthetic sets\n")
for s in sets:
    res, ratios = load_runs(s)
    if res is None:
        continue
    lines.append("### %s\n" % s)
    lines.append(table(res) + "\n")
    lines.append(runs_line(ratios) + "Targets: " + verdict(res) + "\n")
lines.append("## Real recordings (negatives)\n")
real, real_ratios = load_runs("realdata")
if real is None:
    lines.append("realdata not found at `%s`: no table.\n" % realdata)
else:
    lines.append("All recordings of `%s` in one run (%s).\n" % (realdata, ", ".join(os.path.basename(r) for r in real["recordings"])))
    lines.append(table(real) + "\n")
    lines.append(runs_line(real_ratios) + "Targets: " + verdict(real, negatives=True) + "\n")

# Distance plot: every synthetic set pooled, every brick (the unrestricted runs), bins as
# eval::distanceBin.
pooled = {}
for s in sets:
    res = load(s + ".all") or load_runs(s)[0]
    if res is None:
        continue
    for a in res["approaches"]:
        if not a["ran"]:
            continue
        bins = pooled.setdefault(a["name"], {})
        for b in a["distance"]:
            t = b["tally"]
            acc = bins.setdefault(b["bin"], [0, 0, 0.0])
            m = t["correct"] + t["drifted"]
            acc[0] += t["visible"]
            acc[1] += m
            if t["mean_error_m"] is not None:
                acc[2] += t["mean_error_m"] * m
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
plot_rows = ["| approach | " + " | ".join(next(iter(pooled.values())).keys()) + " |"] if pooled else []
if pooled:
    plot_rows.append("|---|" + "---:|" * len(next(iter(pooled.values()))))
for name, bins in pooled.items():
    labels = [k for k, v in bins.items() if v[0] > 0]
    rec = [bins[k][1] / bins[k][0] for k in labels]
    err = [100 * bins[k][2] / bins[k][1] if bins[k][1] else float("nan") for k in labels]
    ax1.plot(labels, rec, marker="o", label=name)
    ax2.plot(labels, err, marker="o", label=name)
    plot_rows.append("| %s | " % name + " | ".join(
        ("%.2f / %.1f cm (n=%d)" % (v[1] / v[0], 100 * v[2] / v[1] if v[1] else float("nan"), v[0])) if v[0] else "-"
        for v in bins.values()) + " |")
ax1.set_title("recall by distance (synthetic sets pooled)")
ax1.set_xlabel("brick distance from the camera")
ax1.set_ylabel("recall")
ax1.set_ylim(0, 1.05)
ax2.set_title("mean centre error of matches")
ax2.set_xlabel("brick distance from the camera")
ax2.set_ylabel("cm")
for ax in (ax1, ax2):
    ax.grid(alpha=0.3)
    ax.legend()
fig.tight_layout()
fig.savefig(png, dpi=100)
lines.append("## Recall and centre error against distance\n")
lines.append("![recall and centre error against distance](%s)\n" % os.path.basename(png))
lines.append("Recall / mean centre error (visible bricks) per distance bin, all synthetic sets pooled:\n")
lines.append("\n".join(plot_rows) + "\n")
open(doc, "w").write("\n".join(lines))
print("compare-report: wrote %s and %s" % (doc, png), file=sys.stderr)
PY
