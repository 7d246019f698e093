import sys

from seamantic.cli import main

sys.exit(main())
