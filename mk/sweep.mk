# make test-sweep-engines: one small sweep on the local cores, under GNU parallel and through SLURM (a
# one-node cluster started and stopped by scripts/local-slurm), compared byte for byte; part of `make test` (through test-all).
test-sweep-engines: $(BUILD)/bin/paint_sweep $(BUILD)/bin/paint_sim
	$(Q)GALLIUM_DRIVER=llvmpipe sh scripts/test_suite.sh run $(DP_TEST_LOGS)/scripts sweep_engines \
	  sh tests/test_sweep_engines.sh $(BUILD)/bin
.PHONY: test-sweep-engines

test-all: test-sweep-engines
SCRIPT_CHECKS += sweep_engines

# scripts/sweep_rank.py (ranking points by target statistics of the pooled widths): a second.
test-sweep-rank:
	$(Q)sh scripts/test_suite.sh run $(DP_TEST_LOGS)/scripts sweep_rank /usr/bin/python3 tests/test_sweep_rank.py
.PHONY: test-sweep-rank

test-all: test-sweep-rank
SCRIPT_CHECKS += sweep_rank
