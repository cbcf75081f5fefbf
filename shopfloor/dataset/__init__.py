"""Datasets of test points / cases / suites, import, export and evaluation."""

from shopfloor.dataset.model import Manifest, TestCase, TestPoint, read_dataset, write_dataset

__all__ = ["Manifest", "TestCase", "TestPoint", "read_dataset", "write_dataset"]
