"""``python -m auv_sil.cli``: the ``sil`` command."""
from __future__ import annotations

import sys

from auv_sil.cli.commands import main

sys.exit(main())
