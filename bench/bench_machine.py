"""The machine a benchmark ran on, and a command's time and kernel peak, as the bench scripts record them."""
import json
import os
import re
import subprocess
import time


def machine() -> dict:
    """CPU model, cores, memory and the load average before the run."""
    cpu = "?"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    mem = 0
    for line in open("/proc/meminfo"):
        if line.startswith("MemTotal:"):
            mem = int(line.split()[1]) * 1024
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_bytes": mem, "load_before": open("/proc/loadavg").read().split()[:3]}


def timed(cmd: list, cwd=None, timeout=3600) -> dict:
    """Runs cmd under /usr/bin/time: wall seconds, the kernel's peak RSS, its JSON (stdout), exit status.

    WAVAMR_KEEP_PEAK keeps wavamr from resetting the kernel's high-water mark per
    stage (pipeline/memory.h resetPeakRss), so %M is the whole run's peak."""
    t0 = time.time()
    env = dict(os.environ, WAVAMR_KEEP_PEAK="1")
    r = subprocess.run(["/usr/bin/time", "-f", "WAVAMR_TIME %e %M"] + cmd, capture_output=True, text=True, cwd=cwd, timeout=timeout, env=env)
    m = re.findall(r"WAVAMR_TIME ([0-9.]+) ([0-9]+)", r.stderr)
    out = {"exit": r.returncode, "wall_seconds": float(m[-1][0]) if m else time.time() - t0,
           "kernel_peak_rss_bytes": int(m[-1][1]) * 1024 if m else None}
    if r.returncode != 0:
        out["stderr"] = r.stderr.strip().splitlines()[-3:]
    try:
        out["json"] = json.loads(r.stdout) if r.stdout.strip().startswith("{") else None
    except json.JSONDecodeError:
        out["json"] = None
    return out
