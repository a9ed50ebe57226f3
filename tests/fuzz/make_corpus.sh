#!/usr/bin/env bash
# Regenerates the committed seed corpus under tests/fuzz/corpus/<target>/ (tests/fuzz/README.md).
#
#   tests/fuzz/make_corpus.sh [CSRO_BINARY]      (default build/csro; any build of this tree)
#
# Valid seeds come from the engine itself: one tiny golden run (tests/golden/point_robot_sac.toml,
# 3 tasks, about 2 s) gives the datasets, the checkpoints and the report's files; the config seeds
# are the shipped configs. The checkpoints of that run are 0.8 and 9 MB (the networks' weights),
# so they are shrunk here: every section over 8 KiB (weights, Adam moments) keeps only its first
# 64 bytes, the others (meta, rng, files, last_eval, ...) are kept whole, and the length and
# checksum are recomputed.
# Damaged variants (truncated, bit-flipped, deeply nested, bad fields) are derived from those with
# fixed offsets, so the script gives the same files every time. Needs python3 for the binary edits.
set -euo pipefail
cd "$(dirname "$0")/../.."
csro=${1:-build/csro}
[ -x "$csro" ] || { echo "make_corpus.sh: no csro binary at '$csro' (build first, or pass one)" >&2; exit 2; }

out=tests/fuzz/corpus
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

echo "make_corpus.sh: tiny golden run into $scratch/run"
"$csro" run tests/golden/point_robot_sac.toml --out "$scratch/run" --threads 1 >"$scratch/run.log" 2>&1 ||
  { cat "$scratch/run.log" >&2; exit 1; }
run=$scratch/run

rm -rf "$out"
mkdir -p "$out"/{config,dataset,checkpoint,report}

python3 - "$run" "$out" <<'EOF'
import glob, os, re, struct, sys

run, out = sys.argv[1], sys.argv[2]

def put(target, name, data):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(out, target, name), "wb") as f:
        f.write(data)

def read(path):
    with open(path, "rb") as f:
        return f.read()

def flip(data, offsets):
    b = bytearray(data)
    for o in offsets:
        b[o % len(b)] ^= 0x10
    return bytes(b)

# ---- config: the fuzz target names its input configs/fuzz.toml, so base = "x.toml" is a shipped file
for p in sorted(glob.glob("configs/*.toml")):
    put("config", os.path.basename(p), read(p))
for p in sorted(glob.glob("tests/golden/*.toml")):
    text = read(p).decode()
    text = re.sub(r'base = "\.\./\.\./configs/', 'base = "', text)
    put("config", "golden_" + os.path.basename(p), text)
resolved = read(os.path.join(run, "config.toml")).decode()
put("config", "resolved.toml", resolved)                      # every key, no base
quick = read("configs/point_robot_quick.toml").decode()
put("config", "set_lines.toml",                                # '#set' lines are --set overrides
    quick + "#set algo.meta_batch=4\n#set env.backend=none\n#set data.train_epoch=[100, 110, 100]\n"
    "#set algo.name = \"focal\"\n#set util.seed=7\n")
put("config", "bad_set.toml", quick + "#set =3\n#set nothing\n#set algo.nope=1\n")
put("config", "truncated.toml", resolved[: len(resolved) // 2])
put("config", "unknown_key.toml", 'base = "defaults.toml"\n[algo]\nmeta_bach = 8\n[enva]\nx = 1\n')
put("config", "wrong_types.toml",
    'base = "defaults.toml"\n[algo]\nmeta_batch = 8.5\nname = 3\n[data]\ntrain_epoch = [1, 2]\n')
put("config", "base_loop.toml", 'base = "fuzz.toml"\n')
put("config", "nested_array.toml", "[data]\ntrain_epoch = " + "[" * 300 + "]" * 300 + "\n")
put("config", "nested_inline.toml", "x = " + "{a=" * 300 + "1" + "}" * 300 + "\n")
put("config", "empty.toml", "")

# ---- dataset: the point robot's HDF5 files (10 KiB each; obs_dim 2, act_dim 2)
h5 = read(os.path.join(run, "datasets", "task_00.h5"))
put("dataset", "task_00.h5", h5)
put("dataset", "task_02.h5", read(os.path.join(run, "datasets", "task_02.h5")))
put("dataset", "truncated_4096.h5", h5[:4096])
put("dataset", "truncated_800.h5", h5[:800])
put("dataset", "signature_only.h5", h5[:8])
for i, offsets in enumerate([[100], [300, 301], [1000], [2100], [4500], [6000, 7000], [9000]]):
    put("dataset", "flipped_%d.h5" % i, flip(h5, offsets))
put("dataset", "empty.h5", b"")

# ---- checkpoint: shrunk copies of the trainer's and a behaviour agent's checkpoints
def fnv1a64(data):
    h = 0xcbf29ce484222325
    for c in data:
        h = ((h ^ c) * 0x100000001b3) & 0xffffffffffffffff
    return h

def shrink(data):
    magic, version, count, total = struct.unpack_from("<8sIIQ", data, 0)
    pos = 24
    (hash_len,) = struct.unpack_from("<I", data, pos)
    body = bytearray(data[24 : 28 + hash_len])
    pos = 28 + hash_len
    for _ in range(count):
        (name_len,) = struct.unpack_from("<I", data, pos)
        name = data[pos + 4 : pos + 4 + name_len]
        pos += 4 + name_len
        (size,) = struct.unpack_from("<Q", data, pos)
        payload = data[pos + 8 : pos + 8 + size]
        pos += 8 + size
        if size > 8192:
            payload = payload[:64]
        body += struct.pack("<I", name_len) + name + struct.pack("<Q", len(payload)) + payload
    image = bytearray(magic + struct.pack("<IIQ", version, count, 24 + len(body) + 8)) + body
    return bytes(image + struct.pack("<Q", fnv1a64(image)))

trainer = shrink(read(os.path.join(run, "checkpoints", "latest.ckpt")))
behaviour = shrink(read(os.path.join(run, "behavior", "task_00_step_100.ckpt")))
put("checkpoint", "latest.ckpt", trainer)
put("checkpoint", "behavior.ckpt", behaviour)
put("checkpoint", "truncated.ckpt", trainer[: len(trainer) // 2])
put("checkpoint", "header_only.ckpt", trainer[:24])
put("checkpoint", "magic_only.ckpt", trainer[:5])
put("checkpoint", "bad_magic.ckpt", b"CSROCKPX" + trainer[8:])
put("checkpoint", "bad_version.ckpt", trainer[:8] + struct.pack("<I", 2) + trainer[12:])
put("checkpoint", "flipped.ckpt", flip(trainer, [40, 200]))
put("checkpoint", "trailing.ckpt", trainer + b"\0" * 8)
put("checkpoint", "empty.ckpt", b"")

# ---- report: the selector byte ('0'..'6', see fuzz_entries.hpp), then the file
results = read(os.path.join(run, "results.json"))
progress = read(os.path.join(run, "progress.csv"))
evals = read(os.path.join(run, "eval.jsonl"))
traces = read(os.path.join(run, "trajectories.jsonl"))
put("report", "results.json", b"0" + results)
put("report", "progress.csv", b"1" + progress)
put("report", "eval.jsonl", b"2" + evals)
put("report", "trajectories.jsonl", b"3" + traces)
put("report", "results_truncated.json", b"0" + results[: len(results) // 2])
put("report", "results_nested.json", b"0" + b'{"per_task":' + b"[" * 70 + b"]" * 70 + b"}")
put("report", "results_deep_string.json", b'0{"env":"' + b"[" * 100 + b'"}')
put("report", "progress_crlf.csv", b"1" + progress.replace(b"\n", b"\r\n"))
put("report", "progress_header_only.csv", b"1" + progress.split(b"\n")[0] + b"\n")
put("report", "progress_bad_cell.csv", b"1" + progress.replace(b",1,", b",x,", 1))
put("report", "eval_truncated.jsonl", b"2" + evals[: len(evals) // 2])
put("report", "eval_nested.jsonl", b"2" + b"[" * 65 + b"]" * 65 + b"\n")
put("report", "traces_truncated.jsonl", b"3" + traces[: len(traces) // 3])
put("report", "traces_huge_number.jsonl", b"3" + traces.replace(b'"return":', b'"return":1e999,"x":', 1))
put("report", "empty", b"")
if os.path.exists(os.path.join(run, "latents.jsonl")):  # runs with the latent probe
    latents = read(os.path.join(run, "latents.jsonl"))
    put("report", "latents.jsonl", b"4" + latents)
    put("report", "latents_truncated.jsonl", b"4" + latents[: len(latents) // 2])
collect_csv = read(os.path.join(run, "collect.csv"))
put("report", "collect.csv", b"5" + collect_csv)
put("report", "collect_bad_cell.csv", b"5" + collect_csv.replace(b",", b",x", 1))
if os.path.exists(os.path.join(run, "profile.json")):  # runs with the profiling counters
    prof = read(os.path.join(run, "profile.json"))
    put("report", "profile.json", b"6" + prof)
    put("report", "profile_truncated.json", b"6" + prof[: len(prof) // 2])
    put("report", "profile_negative_calls.json", b"6" + prof.replace(b'"calls": 1', b'"calls": -1', 1))
EOF

du -sh "$out"
for d in "$out"/*/; do echo "  $(basename "$d"): $(ls "$d" | wc -l) files, $(du -sk "$d" | cut -f1) KiB"; done
