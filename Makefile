# dwnb: two commands on a fresh Debian or Ubuntu machine.
#   make demo   set everything up, then run the main job on a bundled example
#   make test   set everything up, then run the whole test suite
# Both are idempotent; the second run only rebuilds what changed.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT_PACKAGES := build-essential cmake libcgal-dev libembree-dev libeigen3-dev libtbb-dev libgmp-dev libmpfr-dev libsuitesparse-dev libopenblas0-pthread poppler-utils
DEMO_OUT := out/demo
DEMO_PATTERN := dwnb/data/patterns/garmentcode/shirt_mean_specification.json
DEMO_IMAGE := dwnb/data/demo/outfit.jpg
PYTEST_ARGS ?=
# pytest-xdist workers for `make test` (a test file stays on one worker, so its module
# fixtures are built once); 0 runs the suite in one process
PYTEST_WORKERS ?= 2
# make data: the default training set (docs/dataset.md), outside the work tree
DATA_OUT ?= $(HOME)/dwnb-data/train
DATA_N ?= 125
DATA_SEED ?= 0
DATA_WORKERS ?= 1
DATA_RAY ?=

.PHONY: all sysdeps venv install build test typecheck demo bench clean data model segmenter sanitize wheel wheel-test

all: install

# System packages: installed only when one is missing.
sysdeps:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip

venv: $(PY)

# Python dependencies: reinstalled when pyproject.toml changes.
$(VENV)/.deps: pyproject.toml | $(PY)
	$(PIP) install -q "scikit-build-core>=0.10" "nanobind>=2.4"
	$(PIP) install -q torch==2.13.0
	$(PIP) install -q $$($(PY) -c "import tomllib;p=tomllib.load(open('pyproject.toml','rb'))['project'];print(' '.join(p['dependencies']+sum(p.get('optional-dependencies',{}).values(),[])))")
	$(PIP) install -q --no-deps mediapipe==0.10.14
	touch $@

# The package itself, editable, with a persistent build folder (incremental C++ builds).
build: sysdeps $(VENV)/.deps
	$(PIP) install -q --no-build-isolation --no-deps -e .
	$(VENV)/bin/dwnb cache

install: build

# Debian's Chromium for the browser tests (tests/ui), when missing and apt is there;
# where it cannot be installed those tests skip and say why.
.PHONY: browser
browser:
	@if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "installing chromium for the browser tests"; \
	  { $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends chromium; } \
	    || echo "chromium could not be installed: the browser tests will be skipped"; \
	fi

test: install browser
	# the type checker over dwnb/ (configuration: pyproject.toml [tool.mypy])
	$(PY) -m mypy
	@# The suite runs on PYTEST_WORKERS xdist workers and the notebooks (nbmake, each in a
	@# real kernel) beside it: most tests are one thread, and this machine has two cores.
	@# The notebooks' log is printed once both are done.
	@mkdir -p build; rm -f build/nbmake.log build/nbmake.rc; \
	( $(PY) -m pytest -q -p no:cacheprovider --nbmake --nbmake-timeout=900 notebooks > build/nbmake.log 2>&1; \
	  echo $$? > build/nbmake.rc ) & \
	echo "$(PY) -m pytest -q -n $(PYTEST_WORKERS) --dist loadfile $(PYTEST_ARGS)  (the notebooks run beside it)"; \
	$(PY) -m pytest -q -n $(PYTEST_WORKERS) --dist loadfile $(PYTEST_ARGS); suite=$$?; wait; \
	echo "notebooks: $(PY) -m pytest -q --nbmake --nbmake-timeout=900 notebooks"; cat build/nbmake.log; \
	nb=$$(cat build/nbmake.rc); [ $$suite -eq 0 ] && [ $$nb -eq 0 ]

# AddressSanitizer + UndefinedBehaviorSanitizer (docs/reliability.md, Sanitizers): dwnb._core
# built with -DDWNB_SANITIZE=ON into $(SANITIZE_BUILD)/ (the editable install is left alone),
# then the C++-facing tests against it with libasan preloaded (tests/sanitize.py). Too long
# for `make test`: run it before each submission.
SANITIZE_BUILD := build-sanitize
SANITIZE_JOBS ?= 2
SANITIZE_TESTS ?= tests/core tests/mesh
sanitize: sysdeps $(VENV)/.deps
	nice -n 5 cmake -S . -B $(SANITIZE_BUILD) -DDWNB_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPython_EXECUTABLE=$(abspath $(PY))
	nice -n 5 cmake --build $(SANITIZE_BUILD) -j $(SANITIZE_JOBS)
	nice -n 5 $(PY) tests/sanitize.py $(SANITIZE_BUILD) -q $(SANITIZE_TESTS) $(PYTEST_ARGS)

# The default training set: DATA_N designs of each of the 12 classes (125: 1,500 designs,
# about 30,000 photos), from DATA_SEED, resumable (run it again to go on), on DATA_WORKERS
# local processes at low priority or on Ray (DATA_RAY=auto or an address).
data: install
	nice -n 10 $(VENV)/bin/dwnb dataset generate --worker draped --classes all --n $(DATA_N) --poses 4 --views 5 \
	  --seed $(DATA_SEED) --out $(DATA_OUT) --workers $(DATA_WORKERS) $(if $(DATA_RAY),--ray $(DATA_RAY))
	$(VENV)/bin/dwnb dataset stats $(DATA_OUT)

# The shipped transformer (dwnb/data/models/transformer/): the training cache of DATA_OUT
# (completed first), then `dwnb train` for MODEL_STEPS steps of the cpu config from
# MODEL_SEED, resumable (MODEL_TMP keeps the optimiser state); the weights, config and
# model card are copied into the package. The recipe of the shipped one: its MODEL_CARD.md.
MODEL_STEPS ?= 1000
MODEL_SEED ?= 0
MODEL_TMP ?= $(HOME)/dwnb-data/model
model: install
	nice -n 10 $(VENV)/bin/dwnb train --data $(DATA_OUT) --cache $(DATA_OUT)/cache --out $(MODEL_TMP) \
	  --steps $(MODEL_STEPS) --val-every 250 --seed $(MODEL_SEED) --threads 1
	mkdir -p dwnb/data/models/transformer
	cp $(MODEL_TMP)/model.safetensors $(MODEL_TMP)/config.json $(MODEL_TMP)/MODEL_CARD.md dwnb/data/models/transformer/

# The shipped garment segmenter (dwnb/data/models/segmenter/): `dwnb train-segmenter` on every
# photo of DATA_OUT's training split for SEG_STEPS steps, resumable (SEG_TMP keeps the state).
SEG_STEPS ?= 1500
SEG_TMP ?= $(HOME)/dwnb-data/segmenter
segmenter: install
	nice -n 10 $(VENV)/bin/dwnb train-segmenter --data $(DATA_OUT) --out $(SEG_TMP) --steps $(SEG_STEPS) --seed 0 \
	  --threads 1
	mkdir -p dwnb/data/models/segmenter
	cp $(SEG_TMP)/model.safetensors $(SEG_TMP)/config.json $(SEG_TMP)/MODEL_CARD.md dwnb/data/models/segmenter/

typecheck: install
	$(PY) -m mypy

demo: install
	@mkdir -p $(DEMO_OUT)
	# the whole pipeline on the bundled outfit photo (a real photo, Apache-2.0: dwnb/data/demo/README.md)
	$(VENV)/bin/dwnb run $(DEMO_IMAGE) --out $(DEMO_OUT)/run
	$(VENV)/bin/dwnb pattern check $(DEMO_PATTERN)
	$(VENV)/bin/dwnb pattern export $(DEMO_PATTERN) --svg $(DEMO_OUT)/shirt.svg --png $(DEMO_OUT)/shirt.png --dxf $(DEMO_OUT)/shirt.dxf --pdf $(DEMO_OUT)/shirt_tiles.pdf
	$(VENV)/bin/dwnb mesh $(DEMO_PATTERN) --max-edge 1.0 --out $(DEMO_OUT)/shirt.obj
	$(VENV)/bin/dwnb render $(DEMO_OUT)/shirt.obj --out $(DEMO_OUT)/shirt_render.png --azimuth 30 --elevation 10
	@echo
	@echo "outputs in $(DEMO_OUT)/:"; ls -1 $(DEMO_OUT) | sed 's/^/  /'

bench: install
	$(PY) benchmarks/mesh_vs_triangle.py

# A wheel of dwnb with the C++ extension and the shared libraries it links (Embree, TBB,
# GMP/MPFR, CHOLMOD, OpenBLAS) vendored and its RPATH repaired by auditwheel (a manylinux
# tag for this glibc), and an sdist, into dist/; `make wheel-test` installs the wheel with
# plain pip into a fresh venv outside the tree and runs dwnb there (tests/wheel_check.py).
WHEEL_BUILD := build-wheel
wheel: sysdeps $(VENV)/.deps
	$(PIP) install -q "auditwheel>=6" "patchelf>=0.17" build
	rm -rf dist build/wheel-raw
	$(PIP) wheel . -q --no-deps --no-build-isolation -w build/wheel-raw --config-settings=build-dir=$(WHEEL_BUILD)
	PATH="$(abspath $(VENV))/bin:$$PATH" $(PY) -m auditwheel repair build/wheel-raw/dwnb-*.whl -w dist  # its patchelf
	$(PY) -m build --sdist --no-isolation --outdir dist .

wheel-test: wheel
	$(PY) tests/wheel_check.py dist/dwnb-*manylinux*.whl

clean:
	rm -rf build $(SANITIZE_BUILD) $(WHEEL_BUILD) dist $(VENV) out
