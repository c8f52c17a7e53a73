#!/usr/bin/python3
"""Markdown tables of bench/results/compress.json (run_compress.py): bits per
value at the same max error, ours (v2), v1 and ZFP's, and at the same PSNR;
throughput. usage: table.py [compress.json]"""
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
r = json.load(open(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "bench", "results", "compress.json")))
print("| field | eps | C | ours b/v | v1 b/v | ZFP b/v, same max err | ZFP/ours | PSNR dB | ZFP b/v, same PSNR | ZFP/ours |")
print("|---|---|---|---|---|---|---|---|---|---|")
for x in r["rows"]:
    o, v1, zm, zp = x["ours"], x["v1"], x.get("zfp_equal_max"), x.get("zfp_equal_psnr")
    if "failed" in o:
        print("| %s | %g | failed | | | | | | | |" % (x["field"], x["eps"]))
        continue
    print("| %s | %g | %.2f | %.3f | %.3f | %.3f | **%.2f** | %.1f | %s | %s |" % (
        x["field"], x["eps"], o["error_over_eps_norm"], o["bits_per_value"], v1.get("bits_per_value", float("nan")),
        zm["bits_per_value"], x["zfp_over_ours_equal_max"], o["psnr"], "%.3f" % zp["bits_per_value"] if zp else "-",
        "%.2f" % x["zfp_over_ours_equal_psnr"] if zp else "-"))
print()
print("| field | eps | ours encode MB/s (encode+write) | v1 encode MB/s | ours/v1 | ours decode MB/s (wall) | ZFP compress MB/s (wall) | ZFP decompress MB/s (wall) |")
print("|---|---|---|---|---|---|---|---|")
for x in r["rows"]:
    o, v1, zm = x["ours"], x["v1"], x.get("zfp_equal_max")
    if "failed" in o or not zm:
        continue
    print("| %s | %g | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f |" % (
        x["field"], x["eps"], o["encode_mb_s"], v1["encode_mb_s"], o["encode_mb_s"] / v1["encode_mb_s"], o["decode_mb_s_wall"],
        zm["compress_mb_s_wall"], zm["decompress_mb_s_wall"]))
