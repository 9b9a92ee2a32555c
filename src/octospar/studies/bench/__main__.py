"""``python -m octospar.studies.bench CASE '[args]'``: run one benchmark case and print its JSON."""

import json
import sys

from octospar.studies.bench import CASES

if __name__ == "__main__":
    print(json.dumps(CASES[sys.argv[1]](*json.loads(sys.argv[2] if len(sys.argv) > 2 else "[]"))))
