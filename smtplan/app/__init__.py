"""The application layer: a closed-loop run wired to its sensors, executor and outputs, the
experiments runner, the benchmarks; the command line sits on top of it."""
