"""``python -m tests.golden``: rewrite the golden files from the FMUs in fmus/ (``make golden``)."""
from tests.golden import write_all

for written in write_all():
    print(written)
