#!/usr/bin/env bash
# Run by container-smoke.sh once the container answers: submit a small job over HTTP, wait for
# it to succeed, download its energy log and a snapshot. SMOKE_URL is the container's address.
set -euo pipefail
url=${SMOKE_URL:?}
body='{"inputs": {"initial": {"lattice": [8, 8]}, "time": {"steps": 300},
       "output": {"energy_every": 50, "snapshot_every": 100, "frame_every": 100, "checkpoint_every": 100}}}'
headers=$(mktemp)
curl -fsS -D "$headers" -o /tmp/probe-submit.json -H 'Content-Type: application/json' \
  -d "$body" "$url/processes/sph-drop/execution"
grep -qi '^HTTP/1.1 201' "$headers" || { echo "probe: submit did not answer 201"; cat "$headers"; exit 1; }
job=$(python3 -c 'import json; print(json.load(open("/tmp/probe-submit.json"))["jobID"])')
echo "probe: submitted job $job"
status=accepted
for _ in $(seq 1 240); do
  status=$(curl -fsS "$url/jobs/$job" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
  case "$status" in successful|failed|dismissed) break ;; esac
  sleep 0.5
done
[ "$status" = successful ] || { echo "probe: job ended $status"; curl -sS "$url/jobs/$job"; exit 1; }
curl -fsS "$url/jobs/$job/outputs/energy.csv" -o /tmp/probe-energy.csv
head -1 /tmp/probe-energy.csv | grep -q '^step,time,e_kinetic' || { echo "probe: bad energy.csv"; exit 1; }
rows=$(($(wc -l < /tmp/probe-energy.csv) - 1))
echo "probe: job $job successful, energy.csv has $rows rows"
curl -fsS "$url/jobs/$job/outputs" | python3 -c 'import json,sys; d=json.load(sys.stdin); print("probe: outputs listed:", len(d.get("outputs", d)))'
# the image has ffmpeg (movie.mp4), libzip (outputs.zip) and the pages
curl -fsS "$url/jobs/$job/outputs/movie.mp4" -o /tmp/probe-movie.mp4
head -c 12 /tmp/probe-movie.mp4 | grep -q ftyp || { echo "probe: no H.264 movie (is ffmpeg in the image?)"; exit 1; }
curl -fsS "$url/jobs/$job/outputs.zip" -o /tmp/probe-outputs.zip
python3 -c 'import sys, zipfile; z = zipfile.ZipFile("/tmp/probe-outputs.zip"); assert z.testzip() is None; print("probe: outputs.zip holds", len(z.namelist()), "files")'
curl -fsS -H 'Accept: text/html' "$url/jobs/$job" | grep -q '<progress id="progress"' || { echo "probe: no job page"; exit 1; }
curl -fsS "$url/presets" | python3 -c 'import json,sys; n = len(json.load(sys.stdin)["presets"]); assert n >= 5, n; print("probe: presets", n)'
echo "probe: movie, outputs.zip, job page and presets served"
