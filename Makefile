# Two commands set everything up on a fresh Debian machine:
#   make demo   installs what is missing, then runs the effect over the bundled captures
#   make test   installs what is missing, then lints (ruff) and runs the test suite
# Both are idempotent and print what they install.

SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
DEB_PACKAGES := mesa-vulkan-drivers libvulkan1 vulkan-tools glslang-tools spirv-tools spirv-cross vulkan-validationlayers \
  vkbasalt xvfb libllvm19

.PHONY: demo test gpu-bench package captures deps debs venv clean

deps: debs venv

debs:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make: installing Debian packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi

venv: $(STAMP)

$(STAMP): pyproject.toml
	@[ -x $(PY) ] || { echo "make: creating $(VENV) (python3 -m venv)"; python3 -m venv $(VENV); }
	@echo "make: installing the harness and its pinned dependencies into $(VENV)"
	@$(PY) -m pip install -q --disable-pip-version-check -e '.[test,render]'
	@touch $(STAMP)

demo: deps
	$(VENV)/bin/ssilvb run --out out/demo
	@for v in 3:ao 5:indirect 9:share 10:albedo; do \
	  $(VENV)/bin/ssilvb run --out out/demo-$${v#*:} --set SSILVB_DebugView=$${v%%:*} --repeat 1 >/dev/null || exit 1; \
	done
	@for d in out/demo/*/; do n=$$(basename $$d); \
	  $(PY) -m harness.preview out/demo/$$n-sheet.png out/demo/$$n/input.png out/demo/$$n/final.png \
	    out/demo-ao/$$n/final.png out/demo-indirect/$$n/final.png out/demo-share/$$n/final.png \
	    out/demo-albedo/$$n/final.png && \
	  echo "demo: out/demo/$$n-sheet.png (input | SSILVB | AO | indirect light | ambient share | albedo estimate)"; \
	done

test: deps
	$(VENV)/bin/ruff check harness tests
	$(PY) -m pytest -q

# On a machine with a GPU: the bench's key configurations timed there (a few minutes), into docs/bench/gpu-*.
gpu-bench: deps
	$(PY) -m harness.bench.gpu

# Re-render every bundled capture from captures/scenes/*.json (Mitsuba 3, CPU). Test size: 320x180 at 400
# directions per pixel, under a minute each. Bench size: 960x540 in captures/bench/, 1024 directions, or 2304
# for the scenes whose indirect light is the noisiest relative to its mean at 400 (emitters, much sky, grazing
# floors, dark surfaces, night), or 16384 for pole (its faint indirect light comes from rare hits on a thin pole):
# 3 to 25 minutes each on two cores, about 20 minutes for pole.
CAPTURE_SCENES := border-light box-corner colour-room dark-scene demo-room emissive-patch fence grazing-far groove \
  open-sky pole stairs sun-no-ambient lamp-room night-street game-ao hdr-plaza holdout-alley holdout-atrium \
  holdout-dusk-field holdout-market holdout-cellar columns shelves creases stairs-below
NOISY_SCENES := emissive-patch open-sky grazing-far dark-scene night-street
FAINT_SCENES := pole
captures: venv
	@for s in $(CAPTURE_SCENES); do \
	  $(VENV)/bin/ssilvb capture render $$s --size 320x180 --spp 400 --overwrite && \
	  $(PY) -m harness.preview --capture captures/$$s captures/previews/$$s.png || exit 1; \
	done
	@for s in $(CAPTURE_SCENES); do \
	  spp=1024; case " $(NOISY_SCENES) " in *" $$s "*) spp=2304;; esac; \
	  case " $(FAINT_SCENES) " in *" $$s "*) spp=16384;; esac; \
	  $(VENV)/bin/ssilvb capture render $$s --size 960x540 --spp $$spp --out captures/bench/$$s --overwrite || exit 1; \
	done

package: venv
	$(PY) -m harness.package dist

clean:
	rm -rf out .cache dist
