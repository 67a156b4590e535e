"""``python -m orchestration.cli``: the ``crane`` command."""
import sys

from orchestration.cli.main import main

sys.exit(main())
