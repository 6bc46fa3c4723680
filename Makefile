# uav_indoor_nav — one-command install, build, test, demo, bench (see README.md).
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
WS := $(ROOT)/catkin_ws
JOBS ?= $(shell nproc)
ENV := source $(ROOT)/scripts/env.sh &&
CATKIN_ARGS := -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON

.PHONY: deps build test demo bench lint clean

deps:
	@bash $(ROOT)/scripts/install_deps.sh

build: deps
	@bash $(ROOT)/scripts/link_workspace.sh
	@$(ENV) catkin_make -C $(WS) $(CATKIN_ARGS) -j$(JOBS) 2>&1 | bash $(ROOT)/scripts/quiet_build.sh

test: build
	@$(ENV) bash $(ROOT)/scripts/run_tests.sh

demo: build
	@$(ENV) bash $(ROOT)/scripts/demo.sh

bench: build
	@$(ENV) bash $(ROOT)/scripts/bench.sh

lint: deps
	@$(ENV) bash $(ROOT)/scripts/lint.sh

clean:
	rm -rf $(WS)/build $(WS)/devel $(WS)/logs
