# The live run (paint_sim --serve): the page's files embedded into libdacpaint, and its browser test in `make test`.
#
# src/live/page/* are the page as a person's browser gets it; src/live/embed.sh turns them into a C table
# (od + awk, no xxd needed) compiled into the host library. `make test-live` runs tests/live/test_browser.py:
# headless Chromium through Selenium, a scripted person teaching a live run (docs/live.md); part of test-all.

LIVE_PAGE := $(sort $(wildcard src/live/page/*))
LIVE_GEN := $(BUILD)/gen/live_assets.c
LIVE_GEN_OBJ := $(BUILD)/obj/$(BUILD)/gen/live_assets.o

$(LIVE_GEN): $(LIVE_PAGE) src/live/embed.sh
	@mkdir -p $(@D)
	@$(if $(Q),echo "  EMBED $(words $(LIVE_PAGE)) files -> $@")
	$(Q)sh src/live/embed.sh $(LIVE_PAGE) > $@.tmp && mv $@.tmp $@

$(HOST_LIB): $(LIVE_GEN_OBJ)

.PHONY: test-live
# The browser test writes under its own temporary folder and stops Chromium, chromedriver and paint_sim by pid.
# Its log (DP_TEST_LOGS/scripts/live_browser.log) ends with a CUnit-style row over its checks.
test-live: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p build/live
	$(Q)sh scripts/test_suite.sh run $(DP_TEST_LOGS)/scripts live_browser \
	  /usr/bin/python3 tests/live/test_browser.py --bin $(BUILD)/bin/paint_sim --shot build/live/live.png

test-all: test-live
SCRIPT_CHECKS += live_browser
