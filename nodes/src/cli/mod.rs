//! The offline command-line tools (`vsr eval`, `vsr terrains`, `vsr calibrate`, `vsr bench`, …).
