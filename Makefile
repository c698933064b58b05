# Two targets do all the set-up (README, Quick start): `make render` and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

$(BIN)/gabor: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --disable-pip-version-check -e '.[test,window]'
	touch $@

.PHONY: render test bench blender-venv
render: $(BIN)/gabor  ## render the default noise to out/noise.png
	mkdir -p out
	$(BIN)/gabor render --out out/noise.png

test: $(BIN)/gabor  ## the whole test suite, one pytest-xdist worker per core
	$(BIN)/python -m pytest -n auto --dist loadgroup

bench: $(BIN)/gabor
	$(BIN)/gabor bench

# Blender as a module, in its own venv (bpy pins numpy 1.26; OpenImageIO needs numpy 2): the
# truth for `--generator blender` (docs/spec.md §11), run only as a subprocess. bpy 5.0 needs
# Python 3.11. Idempotent: a second run finds the stamp and does nothing.
BLENDER_VENV ?= .venv-blender
blender-venv: $(BLENDER_VENV)/.bpy-installed
$(BLENDER_VENV)/.bpy-installed:
	test -x $(BLENDER_VENV)/bin/python || $(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install -q --disable-pip-version-check 'bpy>=4.3,<5.1'
	$(BLENDER_VENV)/bin/python -c 'import bpy' >/dev/null 2>&1
	touch $@

# The README's gallery (docs/images/), rendered by the tool itself.
GALLERY := docs/images
COLORMAP_NAMES := viridis magma inferno plasma cividis
.PHONY: gallery
gallery: $(BIN)/gabor
	$(BIN)/gabor render --quiet --params examples/layers-granite.toml --size 256 --out $(GALLERY)/layers-granite.png
	$(BIN)/gabor render --quiet --params examples/layers-woven.toml --size 256 --out $(GALLERY)/layers-woven.png
	$(BIN)/gabor render --quiet --params examples/layers-woven.toml --size 128 --view panels --spectrum-scale log --out $(GALLERY)/layers-woven-panels.png
	$(BIN)/gabor render --quiet --mode band-limited --a 0.04 --F0-min 0.06 --F0-max 0.14 --omega-min 0.2 --omega-max 1.4 --impulses 32 --size 192 --view panels --fmax 0.2 --spectrum-window 4 --out $(GALLERY)/panels-band-limited.png
	for name in $(COLORMAP_NAMES); do \
	    $(BIN)/gabor render --quiet --mode isotropic --a 0.03 --F0 0.04 --impulses 32 --seed 7 --size 160 --colormap $$name --out $(GALLERY)/colormap-$$name.png || exit 1; \
	done
	$(BIN)/gabor render --quiet --preset report-aniso-2 --a 0.03 --F0 0.06 --size 192 --tileable --colormap magma --out $(GALLERY)/tile.png
	$(BIN)/gabor render --quiet --preset report-aniso-2 --a 0.03 --F0 0.06 --size 192 --colormap magma --out $(GALLERY)/plain.png
	$(BIN)/oiiotool --nosoftwareattrib $(GALLERY)/tile.png --dup --dup --dup --mosaic 2x2 -o $(GALLERY)/tileable-2x2.png
	$(BIN)/oiiotool --nosoftwareattrib $(GALLERY)/plain.png --dup --dup --dup --mosaic 2x2 -o $(GALLERY)/plain-2x2.png
	rm $(GALLERY)/tile.png $(GALLERY)/plain.png
	$(BIN)/gabor render --quiet --view plane --F0 0.1 --size 512x320 --pitch 12 --camera-height 80 --out $(GALLERY)/plane-unfiltered.png
	$(BIN)/gabor render --quiet --view plane --F0 0.1 --size 512x320 --pitch 12 --camera-height 80 --filter --out $(GALLERY)/plane-filtered.png
	$(BIN)/gabor render --quiet --F0 0.2 --zoom 0.25 --size 256 --out $(GALLERY)/zoom-out-unfiltered.png
	$(BIN)/gabor render --quiet --F0 0.2 --zoom 0.25 --size 256 --filter --out $(GALLERY)/zoom-out-filtered.png
	for signal in value phase intensity; do \
	    $(BIN)/gabor render --quiet --omega0 0.5 --a 0.03 --F0 0.06 --impulses 8 --seed 5 --size 192 --signal $$signal --out $(GALLERY)/signal-$$signal.png || exit 1; \
	done
	for profile in sine sawtooth square; do \
	    duty=$$([ $$profile = square ] && echo --duty 0.3); \
	    $(BIN)/gabor render --quiet --omega0 0.5 --a 0.03 --F0 0.06 --impulses 8 --seed 5 --size 192 --signal phasor --profile $$profile $$duty --out $(GALLERY)/signal-phasor-$$profile.png || exit 1; \
	done
	$(BIN)/gabor render --quiet --dim 3 --a 0.03 --F0 0.06 --impulses 16 --seed 5 --size 192 --direction 1,1,0 --out $(GALLERY)/solid-direction-inplane.png
	$(BIN)/gabor render --quiet --dim 3 --a 0.03 --F0 0.06 --impulses 16 --seed 5 --size 192 --direction 1,1,2 --out $(GALLERY)/solid-direction-tilted.png
	$(BIN)/gabor render --quiet --dim 3 --a 0.03 --F0 0.06 --impulses 16 --seed 5 --size 192 --mode isotropic --out $(GALLERY)/solid-isotropic-z0.png
	$(BIN)/gabor render --quiet --dim 3 --a 0.03 --F0 0.06 --impulses 16 --seed 5 --size 192 --mode isotropic --z 40 --out $(GALLERY)/solid-isotropic-z40.png
	$(BIN)/gabor render --quiet --view mesh --mesh sphere --mode isotropic --colormap magma --impulses 32 --mesh-scale 150 --pitch 50 --filter --size 384 --out $(GALLERY)/mesh-sphere.png
	for kind in surface solid; do \
	    $(BIN)/gabor render --quiet --view mesh --mesh torus --surface-noise $$kind --direction 0,1,0 --impulses 32 --mesh-scale 150 --pitch 35 --filter --size 384 --out $(GALLERY)/mesh-torus-$$kind.png || exit 1; \
	done
	$(BIN)/gabor render --quiet --view mesh --mesh torus --surface-fade 0.3 --direction 0,1,0 --impulses 32 --mesh-scale 150 --pitch 35 --filter --size 384 --out $(GALLERY)/mesh-torus-faded.png
