# The PST two-area base case alone (docs/model.md 10): no wind, no event, 10 s.
scenario:
  name: two_area_book
  network: ../networks/two_area_book.yaml
  duration_s: 10.0
  devices: []
