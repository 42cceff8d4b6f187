#!/bin/sh
# Regenerates the key tables of docs/scenario-format.md from the scenario schema: each block
# between <!-- schema:begin NAME --> and <!-- schema:end NAME --> is replaced by the block of the
# same name that `quadforce schema --markdown` prints. The prose around the blocks is kept.
# Usage: scripts/update-schema-docs.sh [path/to/quadforce]   (run from the repository root)
set -eu
bin=${1:-build/release/src/quadforce/cli/quadforce}
generated=$("$bin" schema --markdown)
GENERATED="$generated" python3 - docs/scenario-format.md <<'PY'
import os, re, sys
path = sys.argv[1]
docs = open(path, encoding="utf-8").read()
pattern = r"(?ms)^<!-- schema:begin (\S+) -->\n.*?^<!-- schema:end \1 -->\n"
blocks = {m.group(1): m.group(0) for m in re.finditer(pattern, os.environ["GENERATED"] + "\n")}
missing = [n for n in blocks if f"<!-- schema:begin {n} -->" not in docs]
if missing:
    sys.exit(f"{path} has no block for {', '.join(missing)}: add the marker lines first")
for name, block in blocks.items():
    docs = re.sub(rf"(?ms)^<!-- schema:begin {re.escape(name)} -->\n.*?^<!-- schema:end "
                  rf"{re.escape(name)} -->\n", lambda _: block, docs)
open(path, "w", encoding="utf-8").write(docs)
print(f"{path}: {len(blocks)} schema blocks written")
PY
