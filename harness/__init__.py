"""servoaxis harness: builds the FMUs, runs them in closed loop, measures the fault management."""
