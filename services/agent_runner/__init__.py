"""Shopfloor service."""
