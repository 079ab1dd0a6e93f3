"""What the Snakemake workflow plans, as plain functions of the validated config.

``workflow/rules/common.smk`` binds ``config`` to these functions; the rules call them as
input and params functions. Light imports only (the standard library and the settings
declarations), so planning a workflow never loads the numerical stack.
"""

#: ``plan``: which jobs run and the files they read; ``params``: the options of each job
__all__ = ["params", "plan"]
