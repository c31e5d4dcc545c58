"""Named problems: one module per problem, each with NAME, DESCRIPTION, PARAMETERS and
``main(params=None, *, fast=False, seed=None, progress=None)``.  Found by name by the CLI."""
