"""Studies that regenerate the numbers and figures of the project's documents.

- :mod:`quadflat.studies.rotorpy`: ``python -m quadflat.studies.rotorpy`` writes every number and
  figure of ``docs/ROTORPY.md`` (needs ``pip install ./python[rotorpy]``).
"""
