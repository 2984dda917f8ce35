"""Simplified NPS AUV II dynamics with zero-speed fin stabilisers and fin actuators; plant node owning the sim clock."""
