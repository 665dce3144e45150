# One folder per board (its main(), config and startup) and toolchains/ for cross builds.
# The host simulation is the first board: it lives in host-sim/, whose drivers are plants.
# The Linux/SocketCAN board and the Cortex-M images arrive with their issues.
