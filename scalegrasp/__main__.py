import sys

from scalegrasp.cli import main

sys.exit(main())
