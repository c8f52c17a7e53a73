#!/usr/bin/python3
"""Markdown tables of a run_compress.py result with version 3 (issue 16, part 2):
bits per value of v3 (progressive), v2 and ZFP at the same max error, encode
throughput of v3 against v2, and the prefix reads (bytes a reader at each eps
needs from one file at the smallest eps, its C, against the file encoded at
that eps). usage: table_v3.py [compress_v3.json]"""
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
r = json.load(open(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "bench", "results", "compress_v3.json")))
print("| field | eps | C | v3 b/v | v2 b/v | v3/v2 | ZFP b/v, same max err | ZFP/v3 | v3 encode MB/s | v2 encode MB/s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for x in r["rows"]:
    o, v2, zm = x["ours"], x.get("v2", {}), x.get("zfp_equal_max")
    if "failed" in o or not zm:
        print("| %s | %g | failed | | | | | | | |" % (x["field"], x["eps"]))
        continue
    print("| %s | %g | %.2f | %.3f | %.3f | %.2f | %.3f | **%.2f** | %.1f | %.1f |" % (
        x["field"], x["eps"], o["error_over_eps_norm"], o["bits_per_value"], v2.get("bits_per_value", float("nan")),
        o["bits_per_value"] / v2.get("bits_per_value", float("nan")), zm["bits_per_value"], x["zfp_over_ours_equal_max"],
        o["encode_mb_s"], v2.get("encode_mb_s", float("nan"))))
print()
print("| field | file eps | read at eps | prefix eps | bytes read (header + prefix) | of the file | file encoded at that eps | C of the prefix | proven bound / (eps ||u||) |")
print("|---|---|---|---|---|---|---|---|---|")
for p in r.get("prefixes", []):
    for x in p["reads"]:
        norm_eps = x["max_error"] / x["C"] if x["C"] else float("nan")
        print("| %s | %g | %g | %.3g | %d | %.0f %% | %d | %.2f | %.1f |" % (
            p["field"], p["file_eps"], x["eps"], x["prefix_eps"], x["bytes_needed"], 100.0 * x["bytes_needed"] / p["file_bytes"],
            x["direct_bytes"], x["C"], x["bound"] / norm_eps if norm_eps == norm_eps else float("nan")))
