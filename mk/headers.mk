# Every public header compiles alone, as C99 and as C++ (issue #20): one stamp per header and language,
# made before the C++ suite tests/test_headers.cpp (which includes them all and links a call of each).
PUBLIC_HEADERS := $(wildcard include/dacpaint/*.h)
HEADER_STAMPS := $(patsubst include/dacpaint/%.h,$(BUILD)/headers/%.c.ok,$(PUBLIC_HEADERS)) \
  $(patsubst include/dacpaint/%.h,$(BUILD)/headers/%.cpp.ok,$(PUBLIC_HEADERS))

$(BUILD)/headers/%.c.ok: include/dacpaint/%.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  HDR   $< (C99)")
	$(Q)printf '#include "dacpaint/%s.h"\n' $* | $(CC) -std=c99 -pedantic $(WARN) -D_POSIX_C_SOURCE=200809L \
	  -Iinclude $(PKG_CFLAGS) -x c -fsyntax-only - && touch $@
$(BUILD)/headers/%.cpp.ok: include/dacpaint/%.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  HDR   $< (C++)")
	$(Q)printf '#include "dacpaint/%s.h"\n' $* | $(CXX) -std=c++11 -pedantic $(WARN) -Iinclude $(PKG_CFLAGS) \
	  -x c++ -fsyntax-only - && touch $@

$(BUILD)/tests/test_headers: $(HEADER_STAMPS)
.PHONY: headers
headers: $(HEADER_STAMPS)
