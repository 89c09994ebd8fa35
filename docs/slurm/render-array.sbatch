#!/bin/bash
# Render one frame as a Slurm job array: task k renders horizontal band k of the image
# with `raycast render --crop`; a last job, started when every task has succeeded, merges
# the bands into the whole image (bit for bit what one machine would render).
#
# Submit (the merge waits for the array through --dependency=afterok):
#
#   jid=$(sbatch --parsable docs/slurm/render-array.sbatch scenes/cornell.toml out)
#   sbatch --dependency=afterok:$jid --wrap "raycast merge out/band-*.exr -o out/frame.exr"
#
# Arguments: SCENE OUTDIR. Each task reads the image size from the scene (or WIDTH and
# HEIGHT from the environment) and needs `raycast` on PATH of every node, and OUTDIR on a
# file system all nodes share. Every pixel's samples depend only on its coordinates and
# the seed, so the bands need no coordination and may run on any mix of nodes.
#
# A band that exists is finished (raycast renames it into place only once it is whole),
# so resubmitting the array after some tasks were killed renders only the missing bands.
# `cargo xtask farm --slurm` runs this script on a one-node cluster and checks the frame.
#
#SBATCH --job-name=raycast-frame
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --output=raycast-%A_%a.log

set -euo pipefail
scene=${1:?usage: sbatch render-array.sbatch SCENE OUTDIR}
outdir=${2:?usage: sbatch render-array.sbatch SCENE OUTDIR}
mkdir -p "$outdir"

# The image size: given, or the scene's `[film]` as `raycast info` prints it.
if [[ -z "${WIDTH:-}" || -z "${HEIGHT:-}" ]]; then
    size=$(raycast info "$scene" | sed -n 's/^film: \([0-9]*\)x\([0-9]*\),.*/\1 \2/p')
    read -r WIDTH HEIGHT <<<"$size"
fi

# Band k of n: rows [k·H/n, (k+1)·H/n), the whole width (x1 and y1 are exclusive).
n=${SLURM_ARRAY_TASK_COUNT:-16}
k=${SLURM_ARRAY_TASK_ID:?not running as a Slurm array task}
y0=$(( k * HEIGHT / n ))
y1=$(( (k + 1) * HEIGHT / n ))
band="$outdir/band-$(printf %04d "$k").exr"
if [[ -e "$band" ]]; then
    echo "$band exists: not rendered again"
elif (( y1 > y0 )); then
    # raycast writes the band to a hidden temporary file beside it and renames it into
    # place when it is whole: the merge only ever sees finished bands.
    raycast render "$scene" --width "$WIDTH" --height "$HEIGHT" \
        --threads "${SLURM_CPUS_PER_TASK:-1}" --crop "0,$y0,$WIDTH,$y1" \
        --stats -o "$band"
fi
