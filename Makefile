# mdsl: the two entry points are `make demo` and `make test`. Both set up whatever is missing on a
# fresh Debian 12 machine (system packages with apt-get, Python packages in .venv) and can be run
# again at any time.

VENV        := .venv
PY          := $(VENV)/bin/python
BUILD       := build
DEMO        := demo
APT_PACKAGES := g++ make cmake pkg-config libhdf5-dev libeigen3-dev catch2 python3 python3-venv
JOBS        ?= 2

.PHONY: demo test setup system-packages python-env cpp-tests py-tests clean

demo: setup
	@mkdir -p $(DEMO)
	$(PY) -m mdsl examples/dam_break.mdsl --emit exe -o $(DEMO)/dam_break
	$(DEMO)/dam_break --out $(DEMO)/output --csv $(DEMO)/dam_break.csv --stats $(DEMO)/stats.json
	$(VENV)/bin/mdsl-plot $(DEMO)/output -o $(DEMO)/dam_break.png --color speed
	@echo ""
	@echo "demo outputs:"
	@echo "  snapshots (open in ParaView): $(DEMO)/output/dam_break.xdmf"
	@echo "  particles as CSV:             $(DEMO)/dam_break.csv"
	@echo "  run statistics:               $(DEMO)/stats.json"
	@echo "  picture:                      $(DEMO)/dam_break.png"

test: setup cpp-tests py-tests

cpp-tests: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=$(abspath $(PY))
	cmake --build $(BUILD) -j $(JOBS)
	ctest --test-dir $(BUILD) --output-on-failure

py-tests: setup
	$(PY) -m pytest -q

setup: system-packages python-env

# Installs only the Debian packages that are missing (as root, or through sudo when available).
system-packages:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi

python-env: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $@

clean:
	rm -rf $(BUILD) $(DEMO)
