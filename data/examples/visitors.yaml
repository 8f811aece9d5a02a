# Scripted visitors for the example interaction logs (scripts/record_dialogue_examples.py).
# Each step is an utterance; `after: arrived` waits for the robot's arrival event first
# (the visitor answers the guide's proposal once the guide has made it).
polite:
  title: "A polite visitor's tour (all four departments)"
  steps:
    - say: "Hello, how are you?"
    - say: "Could you please show me the retail department?"
    - {say: "Yes please, I would love to.", after: arrived}
    - {say: "Yes, that would be lovely, thank you.", after: arrived}
    - {say: "Yes please, if it's not too much trouble.", after: arrived}
    - {say: "Thank you very much, that was wonderful.", after: arrived}
    - say: "Goodbye, have a nice day!"
impolite:
  title: "An impatient visitor's tour (declines the last department)"
  steps:
    - say: "hey"
    - say: "Take me to the tourism department now."
    - {say: "yes hurry up", after: arrived}
    - {say: "yes come on, move", after: arrived}
    - {say: "no", after: arrived}
    - say: "bye"
