"""examples/python/plot_intersection.py runs and writes a PNG."""

import subprocess
import sys


def test_plot_intersection_writes_a_png(source_dir, tmp_path):
    out = tmp_path / "intersection.png"
    done = subprocess.run([sys.executable, str(source_dir / "examples/python/plot_intersection.py"),
                           "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 20_000  # axes, paths and text, not an empty canvas
