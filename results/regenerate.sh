#!/usr/bin/env bash
# Regenerate every measured figure in results/ (and the README blocks that include them) from
# one build of relit. Usage, from the repository root:
#
#   bash results/regenerate.sh [WORK]          # WORK: scratch for ground truth (default /tmp/relit-regen)
#
# Optional environment:
#   RELIT_HDRI_DIR   a folder of .exr/.hdr environment maps: adds the envmap-file rows
#                    (results/envmap-files/), ground truth rendered under each of them (at
#                    512 spp: a low sun behind the hand lights a rim thinner than a pixel,
#                    and at 64 spp those views' truth is 16-30 MSE×10³ from its 1024-spp
#                    self), plus a procedural sky whose 0.5° sun holds a third of the energy
#                    (psun: written to WORK/maps/psun.exr). That eval leaves out --decompose
#                    (128 images; the procedural set's rows carry the decomposition). The
#                    shipped figures used seven CC0 Poly Haven maps (city, forest, studio, sunset, and the sunny park,
#                    sky and sunrise, whose suns hold 31-60 % of the energy in 10 texels;
#                    512×256 EXR) from the npm package @pmndrs/assets 1.7.0, whose
#                    hdri/NAME.exr.js files hold each EXR as a base64 data URL:
#                      npm pack @pmndrs/assets@1.7.0 && tar xzf pmndrs-assets-1.7.0.tgz
#                      for n in city forest studio sunset park sky sunrise; do
#                        sed -e "s/^export default 'data:application\/exr;base64,//" -e "s/'.*//" \
#                          package/hdri/$n.exr.js | base64 -d > hdri/$n.exr; done
#   RELIT_RETRAIN=1  also retrain the shipped networks first (light-stage capture, teacher,
#                    students: 3-4 hours on 2 cores, most of it the
#                    students' 432 teacher renders with every grid light and ours' 4500
#                    steps), into models/default/lite.
#
# Which command writes which figure:
#   results/bench.txt              relit bench
#   results/geometry/              relit bench iou (silhouette IoU, depth offsets, overlays)
#   results/scale/                 relit bench scale (frame time per stage against the work)
#   results/texture/               relit bench texture (texture delivery against the truth and
#                                  the frame, the worst texels and pixels, close-ups of the
#                                  fingertips, a fist's knuckles, a pinch and two hands;
#                                  fingertips_before_after.png's top row is an earlier build's)
#   results/table2.md, .csv,
#   results/error_breakdown.md,
#   results/per_image.csv,
#   results/figure7_*.png          relit eval over the procedural held-out envmaps
#   results/envmap-files/          relit eval over the envmap files (RELIT_HDRI_DIR)
#   results/reference/             relit eval with the path-tracer-trained student
#                                  (models/default/lite-reference/) as "ours"
#   results/trade/                 relit bench trade (the presets are read off its front)
#   results/gpu_llvmpipe.txt       relit bench --device gpu on the software adapter (RELIT_GPU=1)
#   results/service.md, soak.md,
#   results/abuse.md,
#   results/loadtest_admission.*   relit-loadtest --service-table, --soak (10 min), --abuse
#                                  (10 min; its verdict is in abuse.md, so a bound that does
#                                  not hold does not stop the script) and --admission
#                                  against a relit serve child (RELIT_LOAD=1)
#   results/texture_delivery.*,
#   results/delivery_quality*.*,
#   results/delivery_stereo*.*     relit-loadtest --delivery-table (1-8 sessions, both
#                                  deliveries; .svg: updates/s against sessions; the stereo
#                                  ones at balanced, 1-2 sessions, with and without
#                                  stereo_shared; RELIT_LOAD=1)
#   README.md include blocks       RELIT_UPDATE_README=1 cargo test --release --test suite readme::
#
# Ground truth is cached in WORK: delete it to render it again.
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-/tmp/relit-regen}"
mkdir -p "$work"
cargo build --release
relit=target/release/relit
models=models/default/lite

if [ "${RELIT_RETRAIN:-0}" = 1 ]; then
    $relit capture synth --out "$work/cap" --quiet
    $relit train teacher --capture "$work/cap" --out "$models" --quiet
    $relit train student --capture "$work/cap" --out "$models" --quiet
    # Ours goes on from its step-500 checkpoint to 1000 steps, then from its step-1000
    # checkpoint to 2000 (the cosine restarts there), then from its step-2000 checkpoint to
    # 3000 with each sample's pull bounded at a loss of 0.01, then to 3500 and to 4500 with
    # the same bound (the shipped weights are the last run's best held-out point). The
    # shipped run trained its first 3000 steps on an older teacher and its first 3500 on
    # the previous specular sub-samples (docs/networks.md).
    $relit train student --capture "$work/cap" --out "$models" --variant student --steps 1000 --quiet
    $relit train student --capture "$work/cap" --out "$models" --variant student --steps 2000 --quiet
    $relit train student --capture "$work/cap" --out "$models" --variant student --steps 3000 --sample-cap 0.01 --quiet
    $relit train student --capture "$work/cap" --out "$models" --variant student --steps 3500 --sample-cap 0.01 --quiet
    $relit train student --capture "$work/cap" --out "$models" --variant student --steps 4500 --sample-cap 0.01 --quiet
    cargo build --release # the shipped weights are embedded in the binary
fi

gt() { # gt DIR HANDS SPP [envgt args...]
    local dir=$1 hands=$2 spp=$3
    shift 3
    if [ ! -f "$dir/.complete" ]; then
        $relit capture envgt --out "$dir" --hands "$hands" --spp "$spp" --cameras 2 --quiet "$@"
        touch "$dir/.complete"
    fi
}

$relit bench >results/bench.txt
$relit bench scale
$relit bench iou --out results/geometry >results/geometry/iou.txt
$relit bench texture --out results/texture

for h in right left both; do gt "$work/gt-$h" "$h" 64; done
$relit eval --captures "right=$work/gt-right,left=$work/gt-left,both=$work/gt-both" \
    --cameras 2 --models "$models" --out results --decompose --quiet

if [ -n "${RELIT_HDRI_DIR:-}" ]; then
    mkdir -p "$work/maps"
    sun="$work/maps/psun.exr"
    [ -f "$sun" ] || $relit envmap --envmap "sky:elev=12,azim=40,size=0.5,sun=3,sky=1,res=1024" --out "$sun"
    files=(--envmap-file "$sun")
    for f in "$RELIT_HDRI_DIR"/*.exr "$RELIT_HDRI_DIR"/*.hdr; do
        [ -e "$f" ] && files+=(--envmap-file "$(realpath "$f")")
    done
    for h in right both; do gt "$work/gtf-$h" "$h" 512 --envmaps 0 "${files[@]}"; done
    $relit eval --captures "right=$work/gtf-right,both=$work/gtf-both" \
        --cameras 2 --models "$models" --out results/envmap-files --quiet
fi

# The path-tracer-trained student (models/default/lite-reference/) beside the shipped
# teacher and baselines: results/reference/.
refmodels="$work/models-reference"
mkdir -p "$refmodels"
cp "$models"/*.safetensors "$refmodels"/
cp models/default/lite-reference/student.safetensors "$refmodels"/student.safetensors
$relit eval --captures "right=$work/gt-right,left=$work/gt-left,both=$work/gt-both" \
    --cameras 2 --models "$refmodels" --out results/reference --quiet
if [ -n "${RELIT_HDRI_DIR:-}" ]; then
    $relit eval --captures "right=$work/gtf-right,both=$work/gtf-both" \
        --cameras 2 --models "$refmodels" --out results/reference/envmap-files --quiet
fi

$relit bench trade

if [ "${RELIT_GPU:-0}" = 1 ]; then
    WGPU_BACKEND=vulkan RELIT_ADAPTER=software $relit bench --device gpu --frames 3 --size 128 >results/gpu_llvmpipe.txt
fi

if [ "${RELIT_LOAD:-0}" = 1 ]; then
    cargo build --release -p relit-loadtest
    load=target/release/relit-loadtest
    $load --service-table results/service.md --json results/service.json --seconds 10 >/dev/null
    $load --admission --sessions 12 --rate 30 --size 64 --seconds 10 --json results/loadtest_admission.json >/dev/null
    $load --soak --sessions 6 --rate 30 --size 128 --seconds 600 --json results/soak.json >/dev/null
    $load --abuse --sessions 1 --rate 72 --fps 30 --size 128 --preset fast --seconds 600 --json results/abuse.json >/dev/null || true
    # Delivery against concurrent sessions (1, 2, 4, 8), texture and frames, at `fast` and
    # at `quality` as an XR client asks it (poses at 72 Hz, 30 updates/s asked at open).
    $load --delivery-table results/texture_delivery.md --json results/texture_delivery.json --preset fast --rate 60 --seconds 10 --size 256 >/dev/null
    $load --delivery-table results/delivery_quality.md --json results/delivery_quality.json --preset quality --rate 72 --fps 30 --seconds 10 --size 256 >/dev/null
    # #32's two sessions asking 15 updates/s each.
    $load --delivery-table results/delivery_quality_15hz.md --json results/delivery_quality_15hz.json --preset quality --rate 72 --fps 15 --seconds 10 --size 256 --delivery-sessions 1,2 >/dev/null
    $load --delivery-table results/delivery_stereo.md --json results/delivery_stereo.json --preset balanced --stereo --rate 72 --fps 30 --seconds 10 --size 256 --delivery-sessions 1,2 >/dev/null
    $load --delivery-table results/delivery_stereo_shared.md --json results/delivery_stereo_shared.json --preset balanced --stereo --stereo-shared --rate 72 --fps 30 --seconds 10 --size 256 --delivery-sessions 1,2 >/dev/null
fi

RELIT_UPDATE_README=1 cargo test --release --test suite readme::
