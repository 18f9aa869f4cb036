"""The SHA-256 of every output file under a folder (`.ci/digest.sh` writes them), with what
changes from one run to the next left out first: run times and the costs measured from them
(JSON keys `seconds`, `total_seconds`, `core_hours`; `N µs`, `N s`, `core-hours` and the time
column of validate's tables in text) and the folder's own absolute path.

    python3 .ci/digest.py DIR > DIR/digest.txt
"""
import hashlib, json, os, re, sys

TIMES = ("seconds", "total_seconds", "core_hours")
TEXT = (".md", ".out", ".txt", ".csv", ".svg", ".json", ".toml")


def drop(v):
    if isinstance(v, dict):
        return {k: drop(x) for k, x in v.items() if k not in TIMES}
    return [drop(x) for x in v] if isinstance(v, list) else v


def clean(data, name, top):
    if not name.endswith(TEXT):
        return data
    text = data.decode("utf-8", "replace").replace(top, "OUT")
    if name.endswith(".json") and any(f'"{k}"' in text for k in TIMES):
        return json.dumps(drop(json.loads(text)), sort_keys=True).encode()
    text = re.sub(r"[0-9.]+(e-?[0-9]+)? ?(µs|ms|s)\b", "T", text)
    text = re.sub(r"[0-9.]+ core-hours|longest [0-9.]+ h", "T", text)
    text = re.sub(r"\| (ok|FAIL|fail|skip) \| [0-9.]+ \|", r"| \1 | T |", text)
    return text.encode()


def main(top):
    top = os.path.abspath(top)
    for root, dirs, files in sorted(os.walk(top)):
        dirs[:] = sorted(d for d in dirs if d != ".work")
        for f in sorted(files):
            if f in ("digest.txt", "timing.json") or f.endswith((".time", ".tmp", ".log")):
                continue
            path = os.path.join(root, f)
            data = clean(open(path, "rb").read(), f, top)
            print(hashlib.sha256(data).hexdigest(), os.path.relpath(path, top))


main(sys.argv[1])
