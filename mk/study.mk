# make study-teacher: the teacher-model study of issue #14 (docs/comparison.md's study block, docs/img/study_teacher.svg).
.PHONY: study-teacher
study-teacher: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-teacher docs/img
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_teacher.py $(BUILD)/bin $(BUILD)/study-teacher docs/comparison.md \
	  docs/img/study_teacher.svg

# make study-speed: speed generalization of issue #26 (docs/comparison.md's study-speed block, docs/img/study_speed.svg).
.PHONY: study-speed
study-speed: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-speed docs/img
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_speed.py $(BUILD)/bin $(BUILD)/study-speed docs/comparison.md \
	  docs/img/study_speed.svg
