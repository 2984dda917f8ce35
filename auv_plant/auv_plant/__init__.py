"""Simplified NPS AUV II dynamics with zero-speed fin stabilisers and fin actuators; plant node owning the sim clock.

Pure cores (numpy only, no rclpy): ``params`` (VehicleParams, errors), ``fins``
(FinParams, fin_force, fin_wrench), ``actuator`` (ActuatorMode, ActuatorParams), ``model``
(PlantParams, Plant, f, rk4_step), ``frames`` (NED/FRD <-> ENU/FLU). ``bench`` times a step.
"""
