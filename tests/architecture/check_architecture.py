#!/usr/bin/python3
"""The dependency rules of the tree (docs/architecture.md), checked on the
#include lines of every C++ file under common/, firmware/ and hil_plant/.

  tests/architecture/check_architecture.py [--root DIR]

Parts and what each may include (project headers; any part may include
itself):
  common_mcu        common/{control,model,protocol,bus,fixed,math}: MCU-safe,
                    Eigen and the freestanding standard library only; inside
                    it, model/ sits below control/ (model never includes control)
  common_error      common/error: host-only error type (Error, Result, Status),
                    header-only, includes no other part
  common_config     common/config: host-only scenario loader
  common_design     common/design: host-only design analysis of a scenario
  common_host       common/host: host-only plumbing (SocketCAN, clock, CLI, JSON)
  firmware_app      firmware/app: the control task
  firmware_linux    firmware/platform/linux: hil-firmware
  firmware_stm32    firmware/platform/stm32: the MCU (STM32F405 and STM32F205)
  plant_emulator    hil_plant/emulator: the emulator and its stepper (MCU-safe)
  plant_run         hil_plant/run: a run's plan and records (host)
  plant_process     hil_plant/process: hil-plant
  plant_sim         hil_plant/sim: hil-sim
  plant_sweep       hil_plant/sweep: hil-sweep
  plant_mcu_header  hil_plant/mcu_header: hil-scenario-header
  plant_fmu         hil_plant/fmu: the FMI 2.0 importer, an FMU as the plant, hil-fmu (host)
  plant_fmu_export  hil_plant/fmu_export: the plant exported as an FMU (a host shared library)
Named composition points, the only crossings between firmware/ and
hil_plant/: hil_plant/sim links the firmware task (and hil_plant/sweep runs
hil-sim's loop), and the MCU's SIL image
(firmware/platform/stm32/images/sil_main.cpp) links the plant's MCU-safe
emulator. Everything the MCU compiles (firmware/platform/stm32, transitively)
must be MCU-safe: no host-only part, no hosted-only standard header.
Exit status 0 when every rule holds, 1 with one line per violation.
"""
import argparse
import os
import re
import sys

MCU_SAFE_COMMON = ("control", "model", "protocol", "bus", "fixed", "math")

HOST_COMMON = {"common_mcu", "common_error", "common_config", "common_design", "common_host"}
ALLOWED = {
    "common_mcu": {"common_mcu"},
    "common_error": {"common_error"},
    "common_config": {"common_mcu", "common_error", "common_config"},
    "common_design": {"common_mcu", "common_design"},
    "common_host": {"common_mcu", "common_error", "common_host"},
    "firmware_app": {"common_mcu", "firmware_app"},
    "firmware_linux": HOST_COMMON | {"firmware_app", "firmware_linux"},
    "firmware_stm32": {"common_mcu", "firmware_app", "firmware_stm32"},
    "plant_emulator": {"common_mcu", "plant_emulator"},
    "plant_run": HOST_COMMON | {"plant_emulator", "plant_run"},
    "plant_process": HOST_COMMON | {"plant_emulator", "plant_run", "plant_process", "plant_fmu"},
    "plant_sim": HOST_COMMON | {"plant_emulator", "plant_run", "plant_sim", "firmware_app",
                                "plant_fmu"},
    "plant_sweep": HOST_COMMON | {"plant_emulator", "plant_run", "plant_sim", "plant_sweep",
                                  "plant_fmu"},
    "plant_mcu_header": HOST_COMMON | {"plant_emulator", "plant_run", "plant_mcu_header"},
    "plant_fmu": HOST_COMMON | {"plant_emulator", "plant_fmu"},
    "plant_fmu_export": {"common_mcu", "plant_emulator", "plant_fmu", "plant_fmu_export"},
}

# Parts that are MCU-safe by declaration: no hosted standard header, ever.
MCU_SAFE_PARTS = ("common_mcu", "firmware_app", "plant_emulator")
# Parts the MCU build may never reach.
HOST_ONLY_PARTS = ("common_error", "common_config", "common_design", "common_host", "firmware_linux",
                   "plant_run", "plant_process", "plant_sim", "plant_sweep", "plant_mcu_header",
                   "plant_fmu", "plant_fmu_export")

# The MCU's SIL image may use the plant's MCU-safe emulator (its one exception).
SIL_IMAGE = "firmware/platform/stm32/images/sil_main.cpp"
SIL_EXTRA = {"plant_emulator"}

# Layers inside common_mcu: a folder may not include the folders above it.
COMMON_BELOW = {"model": ("control",), "math": ("control", "model", "protocol", "bus"),
                "fixed": ("control", "model", "protocol", "bus")}

# Standard headers that need a hosted library (heap, I/O, threads, OS).
HOSTED_ONLY = {
    "string", "string_view", "vector", "map", "unordered_map", "set", "unordered_set", "list",
    "deque", "memory", "functional", "iostream", "ostream", "istream", "sstream", "fstream",
    "filesystem", "thread", "mutex", "condition_variable", "future", "regex", "chrono",
    "optional", "variant", "any", "exception", "stdexcept", "locale", "random", "cstdio",
    "cstdlib", "ctime", "csignal",
}
HOSTED_PREFIXES = ("sys/", "linux/", "net/", "toml++", "nlohmann", "CLI/", "gtest", "gmock",
                   "unistd", "fcntl", "poll", "pthread")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_EXT = (".hpp", ".cpp", ".h", ".cc")


def part_of(rel):
    """The part a repository-relative path belongs to, or None (not ruled)."""
    p = rel.split("/")
    if p[0] == "common" and len(p) > 2:
        if p[1] in MCU_SAFE_COMMON:
            return "common_mcu"
        return {"error": "common_error", "config": "common_config", "design": "common_design",
                "host": "common_host"}.get(p[1])
    if p[0] == "firmware" and len(p) > 2:
        if p[1] == "app":
            return "firmware_app"
        if p[1] == "platform" and len(p) > 3:
            return {"linux": "firmware_linux", "stm32": "firmware_stm32"}.get(p[2])
    if p[0] == "hil_plant" and len(p) > 2:
        return {"emulator": "plant_emulator", "run": "plant_run", "process": "plant_process",
                "sim": "plant_sim", "sweep": "plant_sweep",
                "mcu_header": "plant_mcu_header", "fmu": "plant_fmu",
                "fmu_export": "plant_fmu_export"}.get(p[1])
    return None


def layer_problem(rel, target):
    """A common/ MCU-safe folder including one above it, or None."""
    p, t = rel.split("/"), target.split("/")
    if p[0] == "common" and t[0] == "common" and len(p) > 2 and len(t) > 2:
        if t[1] in COMMON_BELOW.get(p[1], ()):
            return f"common/{p[1]} may not include {target} (common/{t[1]} is above it)"
    return None


def includes(path):
    """(line number, kind '<' or '"', target) of every #include in a file."""
    out = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for n, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                out.append((n, m.group(1), m.group(2)))
    return out


def is_hosted(target):
    return target in HOSTED_ONLY or target.startswith(HOSTED_PREFIXES)


def sources(root):
    for top in ("common", "firmware", "hil_plant"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if name.endswith(SOURCE_EXT):
                    full = os.path.join(d, name)
                    yield os.path.relpath(full, root).replace(os.sep, "/")


def check(root):
    """Returns the list of violations (strings)."""
    problems = []
    files = list(sources(root))
    graph = {}
    for rel in files:
        part = part_of(rel)
        if part is None:
            continue
        allowed = ALLOWED[part] | (SIL_EXTRA if rel == SIL_IMAGE else set())
        graph[rel] = []
        for n, kind, target in includes(os.path.join(root, rel)):
            if kind == '"':
                tpart = part_of(target)
                if tpart is None:
                    continue  # generated or local header (e.g. sil_scenario.hpp)
                graph[rel].append((n, target))
                if tpart not in allowed:
                    problems.append(f"{rel}:{n}: {part} may not include {target} ({tpart})")
                elif (layer := layer_problem(rel, target)):
                    problems.append(f"{rel}:{n}: {layer}")
            elif part in MCU_SAFE_PARTS and is_hosted(target):
                problems.append(f"{rel}:{n}: {part} (MCU-safe) may not include <{target}> "
                                "(hosted standard library or host-only library)")
    # Everything the MCU compiles, transitively, must be MCU-safe.
    mcu_roots = [f for f in graph if part_of(f) == "firmware_stm32"]
    seen = set()
    stack = [(f, f) for f in mcu_roots]
    while stack:
        rel, via = stack.pop()
        if rel in seen or not os.path.exists(os.path.join(root, rel)):
            continue
        seen.add(rel)
        part = part_of(rel)
        if part in HOST_ONLY_PARTS:
            problems.append(f"{rel}: host-only, but the MCU build reaches it from {via}")
            continue
        for n, kind, target in includes(os.path.join(root, rel)):
            if kind == '<' and is_hosted(target) and part in MCU_SAFE_PARTS:
                problems.append(f"{rel}:{n}: <{target}> is hosted-only, but the MCU build "
                                f"reaches this file from {via}")
        for n, target in graph.get(rel, []):
            stack.append((target, via))
    problems += check_cmake(root)
    return problems


# CMake targets a folder's CMakeLists.txt may not link (the same rules at
# the build level: a library that links a forbidden target compiles its code).
FORBIDDEN_LINKS = {
    "common": ("hil_firmware", "hil_plant", "hil_sim", "hil_stm32"),
    "firmware": ("hil_plant", "hil_sim"),
    "hil_plant/emulator": ("hil_firmware", "hil_stm32", "hil_sim", "hil_config", "hil_host",
                           "hil_design", "hil_plant_run"),
    "hil_plant/run": ("hil_firmware", "hil_stm32", "hil_sim"),
    "hil_plant/process": ("hil_firmware", "hil_stm32", "hil_sim"),
    "hil_plant/mcu_header": ("hil_firmware", "hil_stm32", "hil_sim"),
    "hil_plant/fmu": ("hil_firmware", "hil_stm32", "hil_sim"),
    "hil_plant/fmu_export": ("hil_firmware", "hil_stm32", "hil_sim", "hil_config", "hil_host",
                             "hil_fmu"),
}
LINK = re.compile(r"target_link_libraries\s*\(([^)]*)\)", re.S)


def check_cmake(root):
    problems = []
    for folder, banned in FORBIDDEN_LINKS.items():
        for d, _, files in os.walk(os.path.join(root, folder)):
            if "CMakeLists.txt" not in files:
                continue
            path = os.path.join(d, "CMakeLists.txt")
            rel = os.path.relpath(path, root).replace(os.sep, "/")
            text = open(path, encoding="utf-8").read()
            for m in LINK.finditer(text):
                words = m.group(1).split()
                for w in words[1:]:
                    if w.startswith(banned):
                        line = text[:m.start()].count("\n") + 1
                        problems.append(f"{rel}:{line}: {words[0]} may not link {w}")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    problems = check(root)
    for p in problems:
        print(f"architecture: {p}")
    if problems:
        print(f"architecture: {len(problems)} violation(s) of docs/architecture.md's rules")
        return 1
    print(f"architecture: ok ({sum(1 for _ in sources(root))} files checked)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
