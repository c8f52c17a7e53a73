"""The machine a benchmark ran on, as the bench scripts record it beside their results."""
import os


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
