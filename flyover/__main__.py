import sys

from flyover.cli import main

sys.exit(main())
