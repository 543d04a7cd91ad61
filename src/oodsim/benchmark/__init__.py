"""Benchmarks: open-water traffic scenarios and the `oodsim bench` command."""
