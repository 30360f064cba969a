# make test-mutants: every mutation of tests/mutants.txt, each alone on a scratch copy of the tree, its suites run;
# fails when one survives or is caught only by other tests than the one it names (scripts/mutants.py,
# docs/reliability.md "Mutations"). test-mutants-core: the core's entries only, run by CI after make test.
# Neither is part of make test: each mutant is a rebuild and a few suites (minutes in all).
.PHONY: test-mutants test-mutants-core
test-mutants:
	$(Q)/usr/bin/python3 scripts/mutants.py
test-mutants-core:
	$(Q)/usr/bin/python3 scripts/mutants.py --core
