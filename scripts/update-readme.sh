#!/usr/bin/env bash
# Regenerates the configuration reference in README.md from the schema (sphdrop schema --markdown).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${SPHDROP:-build/app/sphdrop}
[ -x "$BIN" ] || bash scripts/build.sh
table=$("$BIN" schema --markdown)
python3 - "$table" <<'PY'
import re, sys
table = sys.argv[1].rstrip("\n")
text = open("README.md").read()
new = re.sub(r"(<!-- BEGIN CONFIG REFERENCE -->\n).*?(<!-- END CONFIG REFERENCE -->)",
             lambda m: m.group(1) + table + "\n" + m.group(2), text, flags=re.S)
open("README.md", "w").write(new)
PY
