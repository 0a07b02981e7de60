import sys

from rotor_example.cli import main

sys.exit(main())
