"""Pixels before and after: `gabor render` with two checkouts, compared (issue 24, item 9).

Run by hand, not part of the suite::

    python bench/compare_versions.py OLD_CHECKOUT [--new TREE] [-k GLOB] [--keep DIR]
    python bench/compare_versions.py OLD_CHECKOUT --make-fixtures tests/fixtures/legacy

Each case of CASES is rendered by both checkouts as a raw EXR (display floats where the case
has colours, which raw values do not carry) and as an 8-bit PNG; the table gives, per case,
the largest raw difference in units of the scene's σ (kernel, spectrum and non-value signal
outputs: of the old file's peak |value|) and the 8-bit code differences; the summary says
whether the files' gabor:params records are the same text, else which keys differ. Each
checkout runs its commands in one interpreter of its own (``viewer.cli.main``, the command
line's code path, without a start-up per command), with the checkout first on sys.path.

``--make-fixtures DIR`` renders each case's fixture formats with OLD only and writes them and
``manifest.json`` (the command that made each file) to DIR: tests/test_legacy_files.py checks
that the current code reproduces them from their metadata.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np

TREE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIXTURES = "tests/fixtures/legacy"  # the fixtures' own inputs (params files), from the tree

# name, the command's arguments (no output flag; {tree} = the new tree's root, {fixtures} its
# FIXTURES; a mesh-uv case's output goes to --bake-uv {out}), the fixture formats (FORMATS;
# none: a comparison only), whether it has colours.
CASES = [
    # the views, L09 2-D
    ("noise", "--size 24x16 --impulses 8", ("raw", "png"), False),
    ("noise-preset", "--preset paper --size 32 --center 10,-5 --zoom 0.5", ("png",), False),
    ("isotropic", "--mode isotropic --impulses 8 --size 32 --seed 7", ("raw",), False),
    ("band-limited", "--mode band-limited --F0-min 0.05 --F0-max 0.15 --omega-min 0.2 "
                     "--omega-max 1.2 --impulses 8 --size 32", ("raw",), False),
    ("spectrum-table", "--params {fixtures}/spectrum-table.toml --size 32", ("raw", "png"), False),
    ("kernel", "--view kernel --size 32 --F0 0.1 --omega0 0.5", ("raw", "png"), False),
    ("kernel-spectrum", "--view kernel-spectrum --size 32", ("raw", "png"), False),
    ("kernel-spectrum-log", "--view kernel-spectrum --spectrum-scale log --fmax 0.25 --size 32",
     ("png",), False),
    ("noise-spectrum", "--view noise-spectrum --mode isotropic --spectrum-window 2 --size 32",
     ("raw", "png"), False),
    ("noise-spectrum-band", "--view noise-spectrum --mode band-limited --spectrum-scale log "
                            "--size 32", ("png",), False),
    ("periodogram", "--view periodogram --impulses 8 --size 32", ("raw", "png"), False),
    ("periodogram-hann", "--view periodogram --taper hann --spectrum-scale log --impulses 8 "
                         "--size 32", ("png",), False),
    ("panels", "--view panels --impulses 8 --size 16", ("raw", "png"), False),
    ("plane", "--view plane --impulses 8 --size 32x24 --camera-height 50 --pitch 30 --fov 70 "
              "--yaw 15", ("raw", "png"), False),
    ("plane-filtered", "--view plane --filter --impulses 8 --size 32", ("png",), False),
    # signals
    ("imag", "--signal imag --impulses 8 --size 32", ("raw",), False),
    ("phase", "--signal phase --impulses 8 --size 32", ("raw", "png"), False),
    ("intensity", "--signal intensity --impulses 8 --size 32", ("raw", "png"), False),
    ("phasor-sine", "--signal phasor --impulses 8 --size 32", ("png",), False),
    ("phasor-sawtooth", "--signal phasor --profile sawtooth --impulses 8 --size 32", ("raw",),
     False),
    ("phasor-square", "--signal phasor --profile square --duty 0.3 --impulses 8 --size 32",
     ("png",), False),
    ("phase-filtered", "--signal phase --filter --zoom 0.5 --impulses 8 --size 32", ("raw",),
     False),
    ("kernel-phase", "--view kernel --signal phase --size 32", ("png",), False),
    ("periodogram-intensity", "--view periodogram --signal intensity --impulses 8 --size 32",
     ("png",), False),
    # the pixel filter, tiles
    ("filtered", "--filter --zoom 0.25 --impulses 8 --size 32", ("raw", "png"), False),
    ("filter-width", "--filter --filter-width 1.5 --mode isotropic --impulses 8 --size 32",
     ("raw",), False),
    ("tileable", "--tileable --impulses 8 --size 32", ("raw", "png"), False),
    ("tileable-filtered", "--tileable --filter --zoom 0.5 --impulses 8 --size 32x16", ("raw",),
     False),
    ("tileable-phasor", "--tileable --signal phasor --impulses 8 --size 32", ("png",), False),
    # layers, colour maps, formats
    ("layers", "--params {fixtures}/layers.toml --size 32", ("png", "exr"), True),
    ("viridis", "--colormap viridis --impulses 8 --size 32", ("png",), True),
    ("magma", "--colormap magma --impulses 8 --size 24x16", ("png16",), True),
    ("inferno", "--view kernel-spectrum --colormap inferno --size 32", ("png",), True),
    ("plasma", "--view plane --colormap plasma --impulses 8 --size 32", ("png",), True),
    ("cividis", "--colormap cividis --signal phase --impulses 8 --size 32", ("exr",), True),
    ("png16", "--impulses 8 --size 32", ("png16",), False),
    ("exr-display", "--view periodogram --impulses 8 --size 32", ("exr",), False),
    ("tiff", "--impulses 8 --size 24x16", ("tif",), False),
    # 3-D (solid) noise
    ("solid", "--dim 3 --z 5 --impulses 8 --size 32", ("raw", "png"), False),
    ("solid-direction", "--dim 3 --direction 0.3,0.4,0.8 --impulses 8 --size 32", ("raw",),
     False),
    ("solid-isotropic", "--dim 3 --mode isotropic --impulses 8 --size 32", ("raw",), False),
    ("solid-band", "--dim 3 --mode band-limited --elevation-min -0.5 --elevation-max 0.7 "
                   "--impulses 8 --size 32", ("raw",), False),
    ("solid-filtered", "--dim 3 --filter --zoom 0.5 --impulses 8 --size 32", ("raw",), False),
    ("solid-kernel", "--dim 3 --view kernel --direction 0.6,0,0.8 --size 32", ("raw",), False),
    ("solid-kernel-spectrum", "--dim 3 --view kernel-spectrum --size 32", ("png",), False),
    ("solid-noise-spectrum", "--dim 3 --view noise-spectrum --mode isotropic --size 32",
     ("png",), False),
    ("solid-periodogram", "--dim 3 --view periodogram --filter --impulses 8 --size 32", ("png",),
     False),
    ("solid-panels", "--dim 3 --view panels --impulses 8 --size 16", ("png",), False),
    ("solid-band-filtered", "--dim 3 --mode band-limited --filter --impulses 8 --size 32",
     ("png",), False),
    # Blender's node
    ("blender", "--generator blender --size 32", ("raw", "png"), False),
    ("blender-inputs", "--generator blender --blender-scale 3 --blender-frequency 4 "
                       "--blender-anisotropy 0.5 --omega0 1 --size 24x16", ("raw",), False),
    ("blender-phase", "--generator blender --signal phase --size 32", ("raw",), False),
    ("blender-intensity", "--generator blender --signal intensity --size 32", ("png",), False),
    ("blender-3d", "--generator blender --dim 3 --z 0.3 --direction 0,0.6,0.8 --size 32",
     ("raw",), False),
    ("blender-3d-isotropic", "--generator blender --dim 3 --blender-anisotropy 0 --size 32",
     ("png",), False),
    # the float64 twin
    ("numpy", "--backend numpy --impulses 8 --size 24x16", ("raw",), False),
    ("numpy-filtered-solid", "--backend numpy --dim 3 --filter --impulses 8 --size 16",
     ("raw",), False),
    ("numpy-panels", "--backend numpy --view panels --impulses 8 --size 16", ("png",), False),
    ("numpy-plane", "--backend numpy --view plane --filter --impulses 8 --size 16", ("raw",),
     False),
    ("numpy-blender", "--backend numpy --generator blender --signal intensity --size 16",
     ("raw",), False),
    # meshes (OpenGL only)
    ("mesh", "--view mesh --mesh sphere --impulses 8 --size 32", ("raw", "png"), False),
    ("mesh-orbit", "--view mesh --mesh torus --yaw 30 --pitch 20 --distance 4 --fov 40 "
                   "--mesh-scale 50 --impulses 8 --size 32", ("png",), False),
    ("mesh-flat", "--view mesh --mesh knot --no-shading --impulses 8 --size 32", ("png",), False),
    ("mesh-solid", "--view mesh --mesh sphere --surface-noise solid --direction 0,0.6,0.8 "
                   "--impulses 8 --size 32", ("raw",), False),
    ("mesh-filtered", "--view mesh --mesh sphere --filter --impulses 8 --size 32", ("raw",),
     False),
    ("mesh-viridis", "--view mesh --mesh plane --colormap viridis --impulses 8 --size 32",
     ("png",), True),
    ("bake-uv", "--bake-uv {out} --mesh torus --impulses 8 --size 32", ("raw", "png"), False),
    ("bake-uv-solid", "--bake-uv {out} --mesh sphere --surface-noise solid --impulses 8 "
                      "--size 32", ("png16",), False),
    # larger renders, compared only: the defaults, several tiles, the quads, full-size views
    ("default", "", (), False),
    ("tiles", "--size 300x200 --tile 64 --filter --mode isotropic --impulses 32", (), False),
    ("quads", "--fast-path off --size 256 --mode band-limited", (), False),
    ("panels-128", "--view panels --preset report-aniso-2 --size 128", (), False),
    ("plane-256", "--view plane --filter --pitch 10 --size 256", (), False),
    ("solid-256", "--dim 3 --filter --zoom 0.3 --mode band-limited --size 256", (), False),
    ("blender-512", "--generator blender --blender-anisotropy 0.3 --size 512", (), False),
    ("woven", "--params {tree}/examples/layers-woven.toml --size 256", (), True),
    ("mesh-256", "--view mesh --mesh knot --surface-noise solid --size 256", (), False),
    ("bake-uv-256", "--bake-uv {out} --mesh torus --filter --size 256", (), False),
    ("numpy-128", "--backend numpy --mode isotropic --filter --impulses 16 --size 128", (),
     False),
]

RAW_TOLERANCE = 1e-5  # floats: |Δ| in units of raw_unit (issue 24, item 9)
CODE_SHARE = 1e-3  # 8-bit: pixels one code value off, at most this share

# fixture format: (extension, the output flags)
FORMATS = {"raw": (".exr", ["--raw"]), "png": (".png", []),
           "png16": (".png", ["--bit-depth", "16"]),
           "exr": (".exr", []), "tif": (".tif", ["--raw"])}

# Runs in a checkout's folder with the checkout first on sys.path: the argument lists from
# stdin, each through viewer.cli.main; prints [exit status, last stderr line] per command.
DRIVER = r"""
import contextlib, io, json, sys
sys.path.insert(0, ".")
from viewer import cli
done = []
for argv in json.load(sys.stdin):
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as stop:
            code = stop.code
    done.append([code, (err.getvalue().strip().splitlines() or [""])[-1]])
print(json.dumps(done))
"""


def case_argv(args: str, out: str, fmt: str, tree: str) -> list[str]:
    """The `gabor render` arguments of a case written to `out` in format `fmt`, its input
    files from `tree` ('': paths relative to the repository root)."""
    words = shlex.split(args.replace("{fixtures}", "{tree}/" + FIXTURES)
                        .replace("{tree}/", os.path.join(tree, "")))
    flags = FORMATS[fmt][1]
    if "{out}" in words:
        return ["render", *[out if word == "{out}" else word for word in words], *flags]
    return ["render", *words, "--out", out, *flags]


def run_all(checkout: str, commands: list[list[str]], python: str) -> list[list]:
    """Run `commands` (argument lists of gabor) with the code of `checkout`, in one process."""
    env = {**os.environ, "PYTHONPATH": checkout, "OPENBLAS_NUM_THREADS": "1"}
    done = subprocess.run([python, "-c", DRIVER], input=json.dumps(commands), text=True,
                          capture_output=True, cwd=checkout, env=env, check=False)
    if done.returncode:
        sys.exit(f"{checkout}: the driver failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def read(path: str):
    """Pixels (float32 H×W×C, as stored: 8/16-bit PNGs as their codes), the scene (read by
    the new code) and the gabor:params record as stored (JSON text)."""
    import OpenImageIO as oiio

    from viewer.io.images import read_metadata

    image = oiio.ImageInput.open(path)
    spec = image.spec()
    pixels = image.read_image(format="float")
    record = spec.get_string_attribute("gabor:params")
    image.close()
    if spec.format.basetype in (oiio.UINT8, oiio.UINT16):
        pixels = np.rint(pixels * (255 if spec.format.basetype == oiio.UINT8 else 65535))
    return pixels, read_metadata(path)[0], record


def raw_unit(scene, old: np.ndarray) -> tuple[float, str]:
    """The unit of a raw comparison: the scene's σ where the raw value is the noise (its value
    or imaginary part, l09), else the old file's peak |value| (kernels, spectra, phases,
    intensities, the Blender node's outputs)."""
    if (scene.view in ("noise", "plane", "mesh", "mesh-uv") and scene.signal in ("value", "imag")
            and scene.generator == "l09"):
        return float(scene.sigma), "σ"
    return float(np.abs(old).max()) or 1.0, "peak"


def compare(old_tree: str, new_tree: str, python: str, pattern: str, keep: str | None) -> str:
    cases = [case for case in CASES if fnmatch.fnmatch(case[0], pattern)]
    folder = keep or tempfile.mkdtemp(prefix="gabor-compare-")
    jobs, commands = [], {old_tree: [], new_tree: []}
    for name, args, _, colours in cases:
        for fmt in ("exr" if colours else "raw", "png"):
            for tree, tag in ((old_tree, "old"), (new_tree, "new")):
                out = os.path.join(folder, f"{name}-{fmt}-{tag}{FORMATS[fmt][0]}")
                commands[tree].append(case_argv(args, out, fmt, new_tree))
            jobs.append((name, args, fmt))
    status = {}
    for tree in (old_tree, new_tree):
        start = time.perf_counter()
        status[tree] = run_all(tree, commands[tree], python)
        print(f"{tree}: {len(commands[tree])} renders, {time.perf_counter() - start:.1f} s",
              file=sys.stderr)
    results, worst_raw, worst_png, outside = {}, 0.0, 0, []
    for index, (name, args, fmt) in enumerate(jobs):
        old_out, new_out = (os.path.join(folder, f"{name}-{fmt}-{tag}{FORMATS[fmt][0]}")
                            for tag in ("old", "new"))
        codes = (status[old_tree][index], status[new_tree][index])
        cell, within, largest = measured(old_out, new_out, fmt) \
            if not (codes[0][0] or codes[1][0]) else \
            (f"FAILED: old {codes[0]}, new {codes[1]}", False, 0.0)
        results.setdefault(name, {})[fmt] = cell if within else f"**{cell}**"
        if not within:
            outside.append(f"{name} ({fmt})")
        if fmt == "png":
            worst_png = max(worst_png, int(largest))
        else:
            worst_raw = max(worst_raw, largest)
    rows = [f"| {name} | {shown(args)} | {results[name]['exr' if colours else 'raw']} | "
            f"{results[name]['png']} |" for name, args, _, colours in cases]
    summary = (f"{len(jobs)} comparisons of {len(cases)} commands ({2 * len(jobs)} renders): "
               f"largest raw |Δ| {worst_raw:.2g} (in σ, peak or display units), largest 8-bit "
               f"|Δ| {worst_png} code values; outside the tolerance (raw ≤ {RAW_TOLERANCE:g}, "
               f"8-bit ≤ 1 code on < {100 * CODE_SHARE:g} % of pixels) or failed: "
               f"{', '.join(outside) or 'none'}. Metadata records: "
               f"{'; '.join(sorted(METADATA_CHANGES)) or 'the same text in every file'}.")
    table = ["| case | gabor render … | EXR max \\|Δ\\| | 8-bit PNG max \\|Δ\\| |",
             "|---|---|---:|---:|", *rows]
    if keep is None:
        for entry in os.listdir(folder):
            os.remove(os.path.join(folder, entry))
        os.rmdir(folder)
    return "\n".join([summary, "", *table])


def shown(args: str) -> str:
    """A case's arguments as the table shows them (paths relative to the tree)."""
    text = args.replace("{out}", "OUT").replace("{fixtures}", FIXTURES).replace("{tree}/", "")
    return f"`{text}`" if text else "(the defaults)"


def measured(old_out: str, new_out: str, fmt: str) -> tuple[str, bool, float]:
    """A table cell comparing two renders, whether they agree within issue 24's tolerance
    (floats within RAW_TOLERANCE of raw_unit, display floats absolute; 8-bit PNGs within one
    code value on < CODE_SHARE of the pixels) and the largest difference (in those units)."""
    (old, scene, old_record), (new, _, new_record) = read(old_out), read(new_out)
    if old.shape != new.shape:
        return f"shape {old.shape} → {new.shape}", False, 0.0
    if old_record != new_record:
        METADATA_CHANGES.add(changed(old_record, new_record))
    delta = np.abs(old.astype(np.float64) - new)
    if fmt == "png":
        pixels = old.shape[0] * old.shape[1]
        differing = int(np.count_nonzero(delta.max(axis=-1)))
        return (f"{delta.max():.0f} on {differing} / {pixels} px",
                delta.max() <= 1 and differing < CODE_SHARE * pixels, float(delta.max()))
    value, unit = raw_unit(scene, old) if fmt == "raw" else (1.0, "display")
    largest = float(delta.max()) / value
    return f"{largest:.2g} {unit}", largest <= RAW_TOLERANCE, largest


METADATA_CHANGES: set[str] = set()  # what differed between the records, over all cases


def changed(old: str, new: str) -> str:
    """What differs between two gabor:params records: the keys, top-level and of the scene."""
    old, new = json.loads(old), json.loads(new)
    keys = [key for key in sorted({*old, *new}) if key != "scene" and old.get(key) != new.get(key)]
    keys += [f"scene.{key}" for key in sorted({*old["scene"], *new["scene"]})
             if old["scene"].get(key) != new["scene"].get(key)]
    return "differ in " + ", ".join(keys)


def make_fixtures(old_tree: str, folder: str, python: str, pattern: str) -> str:
    """Render each case's fixture formats with `old_tree` into `folder`; write the manifest."""
    folder = os.path.abspath(folder)
    files, commands = {}, []
    for name, args, formats, _ in CASES:
        if not fnmatch.fnmatch(name, pattern):
            continue
        for fmt in formats:
            file = f"{name}-{fmt}{FORMATS[fmt][0]}"
            files[file] = case_argv(args, file, fmt, "")
            commands.append(case_argv(args, os.path.join(folder, file), fmt, TREE))
    for (file, argv), (code, message) in zip(files.items(), run_all(old_tree, commands, python)):
        if code:
            sys.exit(f"{file}: gabor {shlex.join(argv)}: exit {code}: {message}")
    commit = subprocess.run(["git", "-C", old_tree, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True, check=False).stdout.strip()
    manifest = {"made_by": f"bench/compare_versions.py --make-fixtures, the code of {commit}",
                "paths": "relative to the repository root; each file was written to its name "
                         "in this folder",
                "files": {file: "gabor " + shlex.join(argv) for file, argv in files.items()}}
    with open(os.path.join(folder, "manifest.json"), "w") as stream:
        json.dump(manifest, stream, indent=1, ensure_ascii=False)
        stream.write("\n")
    return f"{len(files)} fixtures in {folder}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", help="the old checkout (its repository root)")
    parser.add_argument("--new", default=TREE, help="the new checkout (default: this tree)")
    parser.add_argument("--python", default=sys.executable,
                        help="the interpreter for both (default: this one)")
    parser.add_argument("-k", default="*", help="only the cases whose name matches (glob)")
    parser.add_argument("--keep", help="write the renders to this folder and keep them")
    parser.add_argument("--make-fixtures", metavar="DIR",
                        help="render the fixtures with OLD into DIR instead of comparing")
    args = parser.parse_args()
    sys.path.insert(0, os.path.abspath(args.new))  # read_metadata, Scene.sigma: the new code's
    old, new = os.path.abspath(args.old), os.path.abspath(args.new)
    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
    print(make_fixtures(old, args.make_fixtures, args.python, args.k) if args.make_fixtures
          else compare(old, new, args.python, args.k, args.keep and os.path.abspath(args.keep)))


if __name__ == "__main__":
    main()
