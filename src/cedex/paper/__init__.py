"""The paper's tables, reproduced with this project's simulator: ``snakemake paper_tables``.

:mod:`.config` reads the run config's ``paper:`` section into the settings, hands and objects
the workflow's rules run (workflow/rules/paper.smk; paths from :mod:`cedex.layout`);
:mod:`.timing` is the timed optimisation; :mod:`.tables` aggregates the settings' filtered
files into ``tables.json`` beside the published numbers of :mod:`.published`;
:mod:`.markdown` writes ``tables.md`` and :mod:`.plots` draws the plots.
"""
