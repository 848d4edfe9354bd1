robot:
  model: biped7.xml
