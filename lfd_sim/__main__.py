"""``python -m lfd_sim SUBCOMMAND ...``: the ``lfd-sim`` console script without needing it on the PATH
(the rerun commands of ``report.html`` use this form)."""

import sys

from lfd_sim.commands import main

sys.exit(main())
