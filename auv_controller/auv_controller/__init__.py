"""Integrated roll/pitch modified exponential reaching-law sliding-mode controller with adaptive-neuron gain tuning; controller node."""
