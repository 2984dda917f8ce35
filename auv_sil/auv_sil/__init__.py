"""Scenario runner, in-process engine, MCAP (rosbag2) recorder, report and replay of the AUV stabilisation SIL bench."""
