"""`python -m knobfusion.dse ...`: see cli.py."""
import sys

from .cli import main

sys.exit(main())
