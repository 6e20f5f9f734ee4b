%YAML:1.0
---œŸtage_width:at%YAML:1.0
--n -qt
:fo 0rix:. ] 000÷0
