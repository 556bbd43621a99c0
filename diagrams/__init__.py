"""Scenario files (YAML) shipped with fpm_drake; see README.md in this folder.

This folder is installed as the package ``fpm_drake.diagrams`` so that the
built-in scenarios are available wherever fpm_drake is installed.
"""
