# The Python package (python/dacpaint, docs/python.md): cffi API mode over our headers and static libraries.
#
#   make python          build/python/dacpaint/ (PYTHONPATH=build/python python3 -c "import dacpaint")
#   make test-python     the pytest suite tests/python/ (also part of make test)
#   make python-bench    BENCH python_replay_steps_per_s (also part of make bench)
#   make install         also puts the package into PREFIX's Python site folder (mk/install.mk; PY_SITEDIR= overrides)
#
# Always built from the plain host libraries (build/lib, position-independent, see PIC in the Makefile), also
# under SAN=1: an ASan-instrumented extension would need the sanitizer runtime preloaded into the interpreter.

PYTHON ?= /usr/bin/python3
PY_BUILD := build/python
PY_PKG := $(PY_BUILD)/dacpaint
PY_SRCS := $(wildcard python/dacpaint/*.py)
PY_GLUE := build/obj/python/csrc/dacpaint_py.o
PY_LINK := $(PY_BUILD)/link.txt
PY_EXT_SUFFIX = $(shell $(PYTHON) -c 'import sysconfig; print(sysconfig.get_config_var("EXT_SUFFIX"))')
PY_EXT = $(PY_PKG)/_native$(PY_EXT_SUFFIX)
# Tests and benchmarks run the package from build/python, without writing __pycache__ into the tree.
PY_ENV := PYTHONPATH=$(CURDIR)/$(PY_BUILD) PYTHONDONTWRITEBYTECODE=1

.PHONY: python python-link test-python python-bench

python: $(PY_EXT) $(patsubst python/dacpaint/%,$(PY_PKG)/%,$(PY_SRCS))

# What the module links: the plain host libraries and the glue object. In the plain build (BUILD=build) this make
# builds them; under SAN=1 (or another BUILD) a make of their own does, and the module is then rebuilt every time.
ifeq ($(BUILD),build)
PY_DEPS := $(CORE_LIB) $(HOST_LIB) $(PY_GLUE)
$(PY_GLUE): $(FLAGS_STAMP)
python-deps: $(PY_DEPS)
else
PY_DEPS := FORCE
python-deps:
	$(Q)$(MAKE) -s --no-print-directory SAN=0 BUILD=build build/lib/libdacpaint.a build/lib/libdacpaint_core.a $(PY_GLUE)
endif
.PHONY: python-deps

# The list build_ffi.py links, rewritten only when it changes (setup.py runs this target too).
python-link: python-deps
	@mkdir -p $(PY_BUILD)
	$(Q)printf '%s\n' $(abspath $(PY_GLUE)) -Wl,--start-group $(abspath build/lib/libdacpaint.a) \
	  $(abspath build/lib/libdacpaint_core.a) -Wl,--end-group $(PKG_LIBS) -lstdc++ -lm > $(PY_LINK).tmp
	$(Q)if cmp -s $(PY_LINK).tmp $(PY_LINK); then rm $(PY_LINK).tmp; else mv $(PY_LINK).tmp $(PY_LINK); fi

$(PY_LINK): python-link
	@:

$(PY_EXT): $(PY_LINK) $(PY_DEPS) python/build_ffi.py python/csrc/dacpaint_py.h $(wildcard include/dacpaint/*.h)
	@$(if $(Q),echo "  CFFI  $@")
	$(Q)$(PYTHON) python/build_ffi.py $(PY_PKG) $(PY_BUILD)/tmp

$(PY_PKG)/%.py: python/dacpaint/%.py
	@mkdir -p $(@D)
	$(Q)cp $< $@

# The suite's conftest.py closes with a CUnit-style summary row, so make test's closing line counts it.
test-python: python $(APPS)
	$(Q)$(PY_ENV) DP_BIN=$(CURDIR)/build/bin DP_ROOT=$(CURDIR) sh scripts/test_suite.sh run $(DP_TEST_LOGS)/scripts \
	  pytest $(PYTHON) -m pytest -q -rs -p no:cacheprovider tests/python

python-bench: python build/bench/bench_cereb
	$(Q)$(PY_ENV) $(PYTHON) tests/python/bench_replay.py build/bench/bench_cereb

# make install / uninstall: the built package (its .py files and the extension) into PY_SITEDIR under DESTDIR.
PY_SITEDIR ?= $(shell $(PYTHON) python/site_dir.py $(abspath $(PREFIX)))
PY_INST_DIR = $(DESTDIR)$(PY_SITEDIR)/dacpaint

.PHONY: python-install python-uninstall
python-install: python
	$(Q)$(INSTALL) -d $(PY_INST_DIR)
	$(Q)$(INSTALL) -m 644 $(PY_PKG)/*.py $(PY_INST_DIR)/
	$(Q)$(INSTALL) -m 755 $(PY_EXT) $(PY_INST_DIR)/
	@$(if $(Q),echo "  INSTALL the Python package in $(PY_INST_DIR)")

# The package's files, then the folders this leaves empty, up to (not including) PREFIX/lib or PREFIX.
python-uninstall:
	$(Q)rm -f $(addprefix $(PY_INST_DIR)/,$(notdir $(PY_SRCS))) $(PY_INST_DIR)/_native$(PY_EXT_SUFFIX)
	$(Q)top='$(DESTDIR)$(abspath $(PREFIX))'; d='$(PY_INST_DIR)'; \
	  while [ -d "$$d" ] && [ "$$d" != "$$top" ] && [ "$$d" != "$$top/lib" ]; do \
	    rmdir --ignore-fail-on-non-empty "$$d"; case "$$d" in "$$top"/*) d=$$(dirname "$$d");; *) break;; esac; done

install: python-install
uninstall: python-uninstall
test-all: test-python
SCRIPT_CHECKS += pytest
bench: python-bench
