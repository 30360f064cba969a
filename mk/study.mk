# make study-teacher: the teacher-model study of issue #14 (docs/comparison.md's study block, docs/img/study_teacher.svg).
.PHONY: study-teacher
study-teacher: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-teacher docs/img
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_teacher.py $(BUILD)/bin $(BUILD)/study-teacher docs/comparison.md \
	  docs/img/study_teacher.svg

# make study-physics: the Box2D settings study of issue #22.3 (docs/simulation.md's table), callgrind counts.
.PHONY: study-physics
study-physics: $(BUILD)/bench/study_physics
	$(Q)sh scripts/study_physics.sh $(BUILD)

# make study-speed: speed generalization of issue #26 (docs/comparison.md's study-speed block, docs/img/study_speed.svg).
.PHONY: study-speed
study-speed: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-speed docs/img
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_speed.py $(BUILD)/bin $(BUILD)/study-speed docs/comparison.md \
	  docs/img/study_speed.svg

# make study-fit: the teacher fitted to Figs. 3 and 4 by a Latin hypercube search (issue #26; configs/paper_fit.yaml,
# docs/comparison.md's study-fit block). 96 points x 8 runs of 3000 iterations: about a minute of CPU.
.PHONY: study-fit
study-fit: $(BUILD)/bin/paint_sim $(BUILD)/bin/paint_sweep
	$(Q)rm -rf $(BUILD)/study-fit && mkdir -p $(BUILD)/study-fit
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_fit.py $(BUILD)/bin $(BUILD)/study-fit docs/comparison.md \
	  configs/paper_fit.yaml

# make study-direction: nonspecific against directional feedback (issue #23), docs/comparison.md's study-direction block,
# docs/img/direction_curves.svg and docs/img/direction/ (60 s with --jobs 2 on this machine, idle).
.PHONY: study-direction
STUDY_JOBS ?= $(shell nproc)
study-direction: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-direction docs/img/direction
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_direction.py $(BUILD)/bin $(BUILD)/study-direction docs/comparison.md \
	  docs/img --jobs $(STUDY_JOBS)

# make study-fixed: issue #22's sensitivity and per-quantity error budget of the core's arithmetic, computed with a
# double model that switches each rounding on alone (the tables of docs/fixed-point.md, "Sensitivity").
.PHONY: study-fixed
$(BUILD)/study/fixed_budget: study/fixed_budget.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(OPT) -ffp-contract=off $(WARN) -std=c11 $(SANFLAGS) -o $@ $< -lm
study-fixed: $(BUILD)/study/fixed_budget
	$(Q)$<

# make study-vision: issue #24's study, the seen CS against the given CS (docs/vision.md includes docs/vision_study.md).
.PHONY: study-vision
study-vision: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-vision
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_vision.py $(BUILD)/bin $(BUILD)/study-vision docs/vision_study.md
