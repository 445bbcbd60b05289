"""Shared pytest configuration: tests mirror the package folders."""
