"""Rule paper_tables: the tables from every setting's filtered files (cedex.paper.tables.write_tables)."""

import logging

from cedex.paper.tables import TablesSpec, write_tables

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO)  # noqa: F821  (Snakemake's script object)
outputs = dict(snakemake.output.items())  # noqa: F821
doc = write_tables(TablesSpec(**snakemake.params.spec), outputs)  # noqa: F821
logging.getLogger("cedex.paper").info("tables -> %s", outputs["md"])
