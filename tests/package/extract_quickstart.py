#!/usr/bin/python3
"""extract_quickstart.py README.md LANG OUTDIR: writes the README's quick-start
blocks of LANG (the fenced block after each `<!-- quickstart:LANG NAME -->`
line) into OUTDIR/NAME; the block named `run` goes to OUTDIR/run.sh.
Fails when no block is found, so a README edit cannot silently drop the test."""
import os
import re
import sys

readme, lang, out = sys.argv[1:4]
text = open(readme, encoding="utf-8").read()
blocks = re.findall(r"<!-- quickstart:%s (\S+) -->\s*\n```[a-z]*\n(.*?)```" % re.escape(lang), text, re.S)
if not blocks:
    sys.exit("no quickstart:%s block in %s" % (lang, readme))
os.makedirs(out, exist_ok=True)
for name, body in blocks:
    path = os.path.join(out, "run.sh" if name == "run" else name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(body)
    print(path)
