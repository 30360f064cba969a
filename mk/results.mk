# docs/results.md and its pictures, made from paint_sim's own outputs (never typed by hand).
.PHONY: results
results: all
	$(Q)$(BUILD)/bin/paint_sim --quiet --out out
	$(Q)$(BUILD)/bin/paint_sim --quiet --config configs/switch.yaml --out out/switch
	$(Q)mkdir -p docs/img
	$(Q)cp out/fig_trace.png out/fig_feedback.png out/fig_weights.png out/paint_reactive_0.png \
	  out/paint_adaptive_0.png docs/img/
	$(Q)cp out/switch/fig_switch.png docs/img/
	$(Q)$(BUILD)/bin/results_md out/summary.csv out/switch/summary.csv > docs/results.md.tmp
	$(Q)mv docs/results.md.tmp docs/results.md
	@echo "docs/results.md written from out/summary.csv and out/switch/summary.csv"
