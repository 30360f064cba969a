# make study-teacher: the teacher-model study of issue #14 (docs/comparison.md's study block, docs/img/study_teacher.svg).
.PHONY: study-teacher
study-teacher: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-teacher docs/img
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_teacher.py $(BUILD)/bin $(BUILD)/study-teacher docs/comparison.md \
	  docs/img/study_teacher.svg

# make study-vision: issue #24's study, the seen CS against the given CS (docs/vision.md includes docs/vision_study.md).
.PHONY: study-vision
study-vision: $(BUILD)/bin/paint_sim
	$(Q)mkdir -p $(BUILD)/study-vision
	$(Q)nice -n 10 /usr/bin/python3 scripts/study_vision.py $(BUILD)/bin $(BUILD)/study-vision docs/vision_study.md
