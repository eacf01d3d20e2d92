"""Reusable numpy networks: the multilayer perceptron and its optimisers."""

from __future__ import annotations

from nrc_cli.nets.mlp import MLP
from nrc_cli.nets.optim import SGD, Adam, make_optimizer

__all__ = ["MLP", "SGD", "Adam", "make_optimizer"]
