# The paper's fuzzy controller in C, in closed loop with the robot's kinematics.
# `make run` exports the controller (needs fuzzyjax), builds and runs the loop.
PYTHON ?= python3
CC ?= cc
BUILD ?= build
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -pedantic -O2

.PHONY: run clean

run: $(BUILD)/robot
	$(BUILD)/robot

$(BUILD)/paper_flc.c $(BUILD)/paper_flc.h: export.py
	$(PYTHON) export.py $(BUILD)

$(BUILD)/robot: main.c $(BUILD)/paper_flc.c $(BUILD)/paper_flc.h
	$(CC) $(CFLAGS) -I$(BUILD) main.c $(BUILD)/paper_flc.c -o $@ -lm

clean:
	rm -rf $(BUILD)
