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

# make study-fixed: issue #22's sensitivity and per-quantity error budget of the core's arithmetic, computed with a
# double model that switches each rounding on alone (the tables of docs/fixed-point.md, "Sensitivity").
.PHONY: study-fixed
$(BUILD)/study/fixed_budget: study/fixed_budget.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(OPT) -ffp-contract=off $(WARN) -std=c11 $(SANFLAGS) -o $@ $< -lm
study-fixed: $(BUILD)/study/fixed_budget
	$(Q)$<
