"""Compare `gabor render --generator blender` with Blender's own Gabor Texture node.

Role: the comparison of docs/spec.md §11 (its table) and of tests/test_blender.py, in one
place. Runs under the project's venv; Blender runs as a subprocess of the Blender venv
(`make blender-venv`; another interpreter: GABOR_BLENDER_PYTHON) through
bench/blender_node.py.

Each case renders a 256² image spanning Blender's unit square: Blender's plane region
0,0 … 1,1 and, by docs/spec.md §1 (pixel col samples x = cx + (col + ½ − W/2)/zoom),
`gabor render --size 256 --zoom 256 --center 0.5,0.5`, whose pixel centres are Blender's
(col + ½)/256. Noise space is Blender's object space, so no other mapping is needed.

    python bench/blender_compare.py [--out DIR]   # the table; DIR: side-by-side PNGs
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
HARNESS = REPO / "bench" / "blender_node.py"
SIZE = 256
SIGNALS = ("value", "phase", "intensity")  # the node's Value, Phase, Intensity
TOLERANCE = 1e-3  # absolute, on the node's own values
QUIET_INTENSITY = 1e-3  # the phase is compared only where the intensity reaches this


@dataclass(frozen=True)
class Case:
    """A parameter set: the node's inputs as `gabor` flags (dim 3: with --z, --direction)."""

    name: str
    flags: dict = field(default_factory=dict)

    def harness_args(self) -> list[str]:
        names = {"blender-scale": "scale", "blender-frequency": "frequency",
                 "blender-anisotropy": "anisotropy", "omega0": "orientation"}
        return [a for k, v in self.flags.items() for a in (f"--{names.get(k, k)}", str(v))]

    def gabor_args(self) -> list[str]:
        return [a for k, v in self.flags.items() for a in (f"--{k}", str(v))]


CASES = (
    Case("2d-a1", {}),
    Case("2d-a0.5", {"blender-scale": 7, "blender-frequency": 3, "blender-anisotropy": 0.5,
                     "omega0": 1.0}),
    Case("2d-a0", {"blender-anisotropy": 0}),
    Case("3d-a1", {"dim": 3, "z": 0.3, "direction": "1,0.5,0.25"}),
    Case("3d-a0.5", {"dim": 3, "z": -1.7, "blender-scale": 4, "blender-anisotropy": 0.5,
                     "direction": "0.2,-0.5,0.7"}),
    Case("3d-a0", {"dim": 3, "z": 0.45, "blender-anisotropy": 0}),
)


def blender_python() -> Path:
    """The Blender venv's interpreter: GABOR_BLENDER_PYTHON, else .venv-blender/bin/python."""
    return Path(os.environ.get("GABOR_BLENDER_PYTHON", REPO / ".venv-blender" / "bin" / "python"))


def why_no_blender() -> str | None:
    """None where bpy runs, else why not (the tests' skip reason)."""
    python = blender_python()
    if not python.exists():
        return f"no Blender venv at {python} (make blender-venv, or set GABOR_BLENDER_PYTHON)"
    probe = subprocess.run([str(python), "-c", "import bpy"], capture_output=True, text=True)
    if probe.returncode:
        return f"{python} cannot import bpy: {probe.stderr.strip()[-200:]}"
    return None


def read_exr(path: Path) -> np.ndarray:
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    try:
        return image.read_image(format="float")
    finally:
        image.close()


def render_blender(case: Case, folder: Path) -> tuple[dict, dict]:
    """Blender's three outputs (H×W float32 each) and the harness's timing record."""
    out = folder / f"blender-{case.name}.exr"
    done = subprocess.run([str(blender_python()), str(HARNESS), "--out", str(out),
                           "--size", str(SIZE), "--region", "0,0,1,1", *case.harness_args()],
                          capture_output=True, text=True, timeout=300)
    if done.returncode:
        raise RuntimeError(f"blender_node.py failed: {done.stderr.strip()[-800:]}")
    record = json.loads(done.stdout.strip().splitlines()[-1])
    pixels = read_exr(out)
    return {name: pixels[..., c] for c, name in enumerate(SIGNALS)}, record


def gabor_render_args(case: Case, signal: str, out: Path, backend: str = "gl") -> list[str]:
    """The arguments of `gabor` that render `case`'s SIGNAL over the node's unit square to
    the raw file `out`."""
    return ["render", "--generator", "blender", "--size", str(SIZE), "--zoom", str(SIZE),
            "--center", "0.5,0.5", "--signal", signal, "--raw", "--quiet", "--backend", backend,
            *case.gabor_args(), "--out", str(out)]


def render_gabor(case: Case, signal: str, folder: Path, backend: str = "gl") -> np.ndarray:
    """`gabor render --generator blender … --signal SIGNAL --raw` (H×W float32)."""
    out = folder / f"gabor-{case.name}-{signal}-{backend}.exr"
    command = [sys.executable, "-m", "viewer.cli", *gabor_render_args(case, signal, out, backend)]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run(command, capture_output=True, text=True, env=env, cwd=REPO,
                          timeout=600)
    if done.returncode:
        raise RuntimeError(f"gabor render failed: {done.stderr.strip()[-800:]}")
    return read_exr(out)[..., 0]


def differences(ours: np.ndarray, theirs: np.ndarray, signal: str,
                intensity: np.ndarray) -> np.ndarray:
    """|ours − theirs| per compared pixel: the phase modulo 1, where intensity ≥ 1e-3."""
    d = np.abs(ours.astype(np.float64) - theirs)
    if signal == "phase":
        d = np.minimum(d, 1.0 - d)[intensity >= QUIET_INTENSITY]
    return d.ravel()


def summary(d: np.ndarray) -> tuple[float, float]:
    """(max abs difference, % of pixels within TOLERANCE)."""
    return float(d.max()), 100.0 * float(np.mean(d <= TOLERANCE))


def side_by_side(ours: np.ndarray, theirs: np.ndarray, path: Path):
    """ours | Blender's | |diff| × 1000 (clamped), one grey PNG."""
    import OpenImageIO as oiio

    diff = np.clip(np.abs(ours - theirs) * 1000.0, 0, 1)
    row = np.hstack([np.clip(ours, 0, 1), np.clip(theirs, 0, 1), diff]).astype(np.float32)
    image = oiio.ImageOutput.create(str(path))
    image.open(str(path), oiio.ImageSpec(row.shape[1], row.shape[0], 1, "uint8"))
    image.write_image(row[..., None])
    image.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "out" / "blender-compare")
    args = parser.parse_args(argv)
    reason = why_no_blender()
    if reason:
        print(f"blender_compare: {reason}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    print("| case | output | max abs diff | % within 1e-3 | Blender render s |")
    print("|---|---|---:|---:|---:|")
    for case in CASES:
        theirs, record = render_blender(case, args.out)
        for signal in SIGNALS:
            ours = render_gabor(case, signal, args.out)
            worst, within = summary(differences(ours, theirs[signal], signal,
                                                theirs["intensity"]))
            print(f"| {case.name} | {signal} | {worst:.1e} | {within:.3f} | "
                  f"{record['render_s']:.2f} |")
            side_by_side(ours, theirs[signal], args.out / f"{case.name}-{signal}.png")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))  # this checkout's viewer, not an installed one
    sys.exit(main())
