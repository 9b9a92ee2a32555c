from octospar.cli.main import main

main()
