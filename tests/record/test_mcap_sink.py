"""The recordings read back with an independent MCAP implementation: the TypeScript reader of
@mcap/core (what Foxglove uses), run under Node. Skipped when ``node`` or ``npm`` is missing.

The npm packages are installed once into a cache directory and reused: ``$WORKBENCH_NODE_CACHE``
or ``~/.cache/workbench-node``, one subdirectory per set of pinned versions below.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from workbench.record.reader import Recording

SCRIPT = Path(__file__).resolve().parent / "node" / "read_mcap.mjs"
# exact versions, so every machine reads with the same implementation
PACKAGES = {
    "@mcap/core": "2.2.2",  # McapIndexedReader
    "@mcap/nodejs": "1.0.2",  # FileHandleReadable
    "@foxglove/wasm-zstd": "1.0.1",  # zstd chunk decompression (wasm)
}

NODE, NPM = shutil.which("node"), shutil.which("npm")
pytestmark = pytest.mark.skipif(not (NODE and NPM), reason="node and npm are needed for the MCAP cross-check")


def _cache_root() -> Path:
    env = os.environ.get("WORKBENCH_NODE_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "workbench-node"


@pytest.fixture(scope="session")
def node_dir() -> Path:
    """A directory whose node_modules holds PACKAGES; installed on first use, then reused."""
    key = hashlib.sha256(json.dumps(PACKAGES, sort_keys=True).encode()).hexdigest()[:12]
    root = _cache_root() / key
    root.mkdir(parents=True, exist_ok=True)
    done = root / "installed.json"
    with open(root / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # one installer at a time (parallel sessions)
        if done.exists() and json.loads(done.read_text()) == PACKAGES and all(
                (root / "node_modules" / name / "package.json").exists() for name in PACKAGES):
            return root
        (root / "package.json").write_text(json.dumps(
            {"name": "workbench-node-cache", "private": True, "dependencies": PACKAGES}, indent=2))
        try:
            proc = subprocess.run([NPM, "install", "--no-audit", "--no-fund", "--ignore-scripts",
                                   "--loglevel=error"], cwd=root, capture_output=True, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            pytest.skip(f"npm install in {root} timed out (is the npm registry reachable?)")
        if proc.returncode != 0:
            pytest.skip(f"npm install in {root} failed (is the npm registry reachable?):\n{proc.stderr[-2000:]}")
        done.write_text(json.dumps(PACKAGES))
    return root


def read_with_node(node_dir: Path, mcap: Path) -> dict:
    proc = subprocess.run([NODE, str(SCRIPT), str(node_dir), str(mcap)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, f"the Node MCAP reader failed on {mcap}:\n{proc.stderr}"
    return json.loads(proc.stdout)


@pytest.mark.parametrize("demo", ["demo_000.mcap", "demo_001.mcap"])
def test_node_reader_agrees_with_python(recorded_run: Path, node_dir: Path, demo: str):
    path = recorded_run / demo
    js = read_with_node(node_dir, path)
    with Recording.open(path) as rec:
        topics = rec.topics

    assert js["compression"] == ["zstd"]
    assert js["chunks"] >= 1
    assert set(js["topics"]) == set(topics)
    # counted by reading every message (chunk CRCs validated) == the Python reader's counts
    assert {t: v["count"] for t, v in js["topics"].items()} == {t: i.count for t, i in topics.items()}
    # and the summary statistics agree with what is actually in the chunks
    assert all(v["count"] == v["statistics_count"] for v in js["topics"].values()), js["topics"]
    assert js["message_count"] == js["statistics_message_count"] == sum(i.count for i in topics.values())
    for topic, info in topics.items():
        assert js["topics"][topic]["schema_name"] == info.schema, topic
        assert js["topics"][topic]["message_encoding"] == info.encoding, topic
        expected = "protobuf" if info.encoding == "protobuf" else "jsonschema"
        assert js["topics"][topic]["schema_encoding"] == expected, topic
    images = [t for t in topics if t.startswith("/camera/") and t.endswith("/image")]
    assert images, list(topics)
    for topic in ("/tf", "/joint_states", *images):
        assert js["topics"][topic]["count"] > 0, topic
        assert js["topics"][topic]["message_encoding"] == "protobuf", topic
    assert all(js["topics"][t]["schema_name"] == "foxglove.CompressedImage" for t in images)
    assert "manifest" in js["metadata"]
    assert [a["name"] for a in js["attachments"]] == ["config.yaml"]
