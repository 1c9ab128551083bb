"""Grasp strategies: phase machines over HandDriver sensor readings only."""
