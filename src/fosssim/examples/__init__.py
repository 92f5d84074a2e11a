"""Worked examples of users' modules: each is shown in the docs and run by the tests.

``stub.py`` is the module the web app's code editor starts with.
"""
