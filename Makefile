# georover — the two commands of the README, and a few more.
#   make demo   install deps if missing, build (release), run the main job
#   make test   install deps if missing, build (release), run the whole test suite (ctest)
JOBS ?= $(shell nproc)
.PHONY: deps configure build demo test test-asan fuzz bench clean navigate-seeds mission-seeds

deps:
	@scripts/install-deps

configure: deps
	@cmake --preset release >/dev/null

build: configure
	@cmake --build --preset release -j $(JOBS)

demo: build
	@build/release/georover mission --out out/mission

test: build
	@ctest --preset release -j $(JOBS)

test-asan: deps
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)
	@ctest --preset asan -j $(JOBS)

FIRMWARE_ELF := build/release/firmware/georover.elf
.PHONY: firmware
# make firmware   build only the Uno firmware (build/release/firmware/georover.{elf,hex}) and check its size
firmware: configure
	@cmake --build --preset release --target firmware
	@scripts/check-firmware-size $(FIRMWARE_ELF)

# make fuzz   the protocol decoder and the scenario loader under libFuzzer + ASan/UBSan, FUZZ_SECONDS in all
#             (default 60, half each)
FUZZ_SECONDS ?= 60
fuzz: deps
	@scripts/run-fuzz $(FUZZ_SECONDS) build/fuzz

bench: build
	@build/release/bench/georover_bench

# georover navigate over seeds 1..20 on the shipped scenarios' acceptance goals (the README's table).
navigate-seeds: build
	@scripts/navigate-seeds build/release/georover 20

# georover mission over seeds 1..20 on the four mission scenarios, judged by issue 11 §6 (the README's table).
mission-seeds: build
	@scripts/mission-seeds build/release/georover 20

clean:
	rm -rf build out
