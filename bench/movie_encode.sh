#!/usr/bin/env bash
# Movie size and encode cost of finished runs: `sphdrop movie RUN --out TMP` REPEAT times per
# run, printing frames, movie bytes, wall seconds and CPU seconds (user + sys, ffmpeg included)
# of each encode, and the movie's PSNR against its frames (ffmpeg's psnr filter, once per run).
# CPU seconds are the figure to compare on a shared machine.
#   usage: bench/movie_encode.sh RUN_DIR... [REPEAT=3]     (SPHDROP=path/to/sphdrop)
set -euo pipefail
BIN=${SPHDROP:-build/app/sphdrop}
REPEAT=${REPEAT:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-28s %6s %10s %8s %8s %8s\n" run frames bytes wall_s cpu_s psnr_db
for run in "$@"; do
  frames=$(ls "$run"/frames/frame_*.png | wc -l)
  for i in $(seq "$REPEAT"); do
    /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$BIN" movie "$run" --out "$tmp/movie.mp4" > /dev/null
    read -r wall user sys < "$tmp/time"
    [ "$i" = 1 ] && psnr=$(cd "$run/frames" && ffmpeg -hide_banner -nostdin -i "$tmp/movie.mp4" \
      -framerate 10 -pattern_type glob -i 'frame_[0-9]*.png' \
      -lavfi "[0:v]format=rgb24[a];[1:v]format=rgb24,pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white[b];[a][b]psnr" \
      -f null - 2>&1 | grep -o "average:[0-9.]*" | cut -d: -f2)
    printf "%-28s %6d %10d %8.2f %8.2f %8s\n" "$(basename "$run")" "$frames" "$(stat -c %s "$tmp/movie.mp4")" \
      "$wall" "$(echo "$user + $sys" | bc)" "$psnr"
  done
done
