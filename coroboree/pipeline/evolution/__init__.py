"""The evolution family's jobs: locomotion runs, their re-evaluation, selection, filter evolution."""
