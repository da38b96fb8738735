# tests/fuzz/fuzz.mk - fuzzing ray's scene loader and renderer; the main
# makefile includes it, and it uses that makefile's LIBSRC, HEADERS, CC,
# ALL_CFLAGS, LDFLAGS and LDLIBS.  Run every command from the top folder.
#
#   make fuzz-replay   build/tests/fuzz/replay: the harness with a main, gcc
#   make fuzz-regress  replay scenes/, tests/bad/, tests/fuzz/seeds/ and
#                      tests/fuzz/findings/ under gcc's ASan and UBSan
#   make fuzz          build/fuzz/fuzz-libfuzzer (clang, libFuzzer + ASan +
#                      UBSan) and how to run a campaign
#   make fuzz-afl      build/fuzz/fuzz-afl (AFL++'s afl-clang-fast), when
#                      AFL++ is installed
#
# Nothing here installs anything.  On Debian: apt-get install clang
# libclang-rt-14-dev (for make fuzz) and afl++ (for make fuzz-afl).

# Including this file must not change the default goal of the makefile.
FUZZ_SAVED_GOAL := $(.DEFAULT_GOAL)

FUZZ_DIR    = tests/fuzz
FUZZ_SRC    = $(LIBSRC) $(FUZZ_DIR)/fuzz.c
FUZZ_DEPS   = $(FUZZ_SRC) $(HEADERS)
FUZZ_BUILD  = build/fuzz
FUZZ_CORPUS = $(FUZZ_BUILD)/corpus
FUZZ_SAN    = $(SANITIZE)
FUZZ_CLANG  = clang
FUZZ_CFLAGS = -g -O1 -std=c99 -ffp-contract=off
AFL_CC      = afl-clang-fast

.PHONY: fuzz fuzz-replay fuzz-regress fuzz-afl fuzz-clean

# The replay program is the main makefile's build/tests/fuzz/replay (make test
# runs it); fuzz-regress runs its sanitizer build.
fuzz-replay: $(B)tests/fuzz/replay

fuzz-regress:
	$(MAKE) -s P=build/san/ CFLAGS="-O1 -g $(SANITIZE)" \
	    LDFLAGS="$(SANITIZE)" build/san/tests/fuzz/replay
	build/san/tests/fuzz/replay scenes tests/bad $(FUZZ_DIR)/seeds \
	    $(FUZZ_DIR)/findings

fuzz: $(FUZZ_BUILD)/fuzz-libfuzzer
	@echo "To run a campaign (the corpus is scratch: keep it out of git):"
	@echo "  mkdir -p $(FUZZ_CORPUS) && cp scenes/*.txt tests/bad/*.txt $(FUZZ_DIR)/seeds/*.txt $(FUZZ_CORPUS)/"
	@echo "  $(FUZZ_BUILD)/fuzz-libfuzzer -max_len=4096 -timeout=10 \\"
	@echo "      -rss_limit_mb=2048 -dict=$(FUZZ_DIR)/scene.dict \\"
	@echo "      -print_final_stats=1 -max_total_time=3600 $(FUZZ_CORPUS)"
	@echo "(add -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 to go on"
	@echo "past findings.)  A crash is written to ./crash-*; minimise it with"
	@echo "  $(FUZZ_BUILD)/fuzz-libfuzzer -minimize_crash=1 -runs=10000 crash-..."
	@echo "and keep it as $(FUZZ_DIR)/findings/NAME.txt (make fuzz-regress)."

$(FUZZ_BUILD)/fuzz-libfuzzer: $(FUZZ_DEPS)
	@mkdir -p $(FUZZ_BUILD)
	$(FUZZ_CLANG) $(FUZZ_CFLAGS) -fsanitize=fuzzer $(FUZZ_SAN) -I. \
	    -o $@ $(FUZZ_SRC) $(LDLIBS)

# afl-clang-fast links AFL++'s own libFuzzer driver for -fsanitize=fuzzer.
fuzz-afl: $(FUZZ_BUILD)/fuzz-afl
	@echo "To run a campaign (-m none: ASan needs the address space):"
	@echo "  mkdir -p $(FUZZ_BUILD)/afl-in && cp scenes/*.txt tests/bad/*.txt $(FUZZ_DIR)/seeds/*.txt $(FUZZ_BUILD)/afl-in/"
	@echo "  AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 \\"
	@echo "      afl-fuzz -m none -t 10000 -x $(FUZZ_DIR)/scene.dict -V 3600 \\"
	@echo "      -i $(FUZZ_BUILD)/afl-in -o $(FUZZ_BUILD)/afl-out -- $(FUZZ_BUILD)/fuzz-afl"

$(FUZZ_BUILD)/fuzz-afl: $(FUZZ_DEPS)
	@command -v $(AFL_CC) >/dev/null 2>&1 || { echo "fuzz-afl:" \
	    "$(AFL_CC) not found (apt-get install afl++)"; exit 1; }
	@mkdir -p $(FUZZ_BUILD)
	$(AFL_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $(FUZZ_SAN) -I. \
	    -o $@ $(FUZZ_SRC) $(LDLIBS)

fuzz-clean:
	rm -rf $(FUZZ_BUILD)

.DEFAULT_GOAL := $(FUZZ_SAVED_GOAL)
