"""Experts and their datasets: TRPO experts, the expert trajectories sampled from them, and Minari
import and export. Imports ``algos.core`` only."""
