from coroboree.cli.main import main

main()
