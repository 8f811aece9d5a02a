# The scenario dataset, in reviewable form. models/nlu/dataset.py expands it deterministically
# (seeded) into lower-case, punctuation-free training utterances with act, slots and politeness.
#
# * entities: canonical slot value -> the everyday words visitors use for it.
# * wrappers: politeness frames around a request verb phrase. {vp} is the phrase, {vping} its
#   gerund ("would you mind taking me ..."). 1 polite, 0 neutral, -1 impolite (scenario.md).
# * acts.<Act>.vps: request verb phrases that get every wrapper; acts.<Act>.phrases: complete
#   sentences by politeness class ("na" = no politeness label). {room} / {direction} are slots.
# * per act: vp_fills / phrase_fills = slot-value draws per template (default copies_per_template),
#   wrapper_fraction = share of wrappers sampled per phrase, noisy_fraction = noisy copies per clean,
#   every_surface = templates filled with every slot word (bare answers), fixed = [text, value, politeness].
# * noise: fillers, text-speak and typo rates applied to copies of the clean sentences.
seed: 20181105
# random_streams: per_template = every template draws from its own stream (seeded by its name), so
# an edit changes only that template's sentences; single = one stream through the whole file (any
# edit redraws everything). The committed NLU checkpoint is trained on per_template (issue 18,
# fourth round); the politeness checkpoint keeps "single" (data/politeness/scenario.yaml).
random_streams: per_template
copies_per_template: 3      # surface-form samples per (template, slot value)
noisy_fraction: 0.35        # extra noisy copies (fillers / text-speak / typos), relative to clean

entities:
  room:
    retail: [the retail department, the retail section, the retail area, retail, the shop,
             the store, the sales area, the shopping area, the retail zone, the retail stand,
             the shops, the retail booth, shopping, the market area, the retail exhibit,
             the shopping one, the retail one, the retail bit, the shop area, the store section,
             the department of retail, the retail department please]
    education: [the education department, the education section, education, the classroom,
                the school, the learning area, the training area, the school area,
                the education area, the teaching area, learning, the lecture area,
                the classroom area, the education exhibit, the e learning area,
                the education one, the school one, the learning bit, the training one]
    tourism: [the tourism department, the tourism section, tourism, the travel area, travel,
              the travel agency, holidays, the holiday area, the tourist area, the travel section,
              the vacation area, trips, the travel desk, the tourism exhibit, the tourist info,
              the travel one, the tourism one, the travel bit, the holiday one, the travel stuff]
    healthcare: [the healthcare department, the healthcare section, healthcare, health care,
                 the medical area, the clinic, the doctor, health, the health department,
                 the medical section, the hospital area, the health area, medicine,
                 the medical department, the healthcare exhibit,
                 the medical one, the health one, the healthcare one, the medical bit, the health stuff]
  # room_compose (models/nlu/dataset.py): every head word of a department alone ("boutique"),
  # with "the" ("the pharmacy") and with every tail ("the checkout demo", "the teaching lab"):
  # visitors name a department by what they expect to see there, plus a word for a place.
  direction:
    forward: [go ahead, go forward, move forward, go straight, move ahead, keep going,
              go straight ahead, move on, drive forward, step forward, go on ahead,
              roll forward, head forward, go a bit forward, move a little forward, advance,
              go forwards, move forwards, go straight on, walk forward, come forward, come closer,
              come a bit closer, come nearer, come closer to me, go more forward, go a little more forward,
              further forward, a bit further forward, go to the front, move to the front, go front,
              move more to the front, move on a bit, come towards me, come over here, approach,
              go further, roll ahead a little, inch forward, get closer]
    backward: [go back, move back, go backwards, move backward, back up, step back,
               reverse, drive backwards, move a bit back, go back a little, back off a bit,
               roll back, take a step back, come back a bit, move backwards, walk back, go backward,
               back off, move away, step away from me, go a step back, back up a little,
               give me some space, move away from me, reverse a little, get back, go more back,
               move to the back, retreat a bit, scoot back]
    left: [go left, move left, move to the left, go to the left, step to the left,
           shift left, slide to the left, move a bit to the left, go to your left, drive left,
           move over to the left, step left, step aside to the left, sidestep to the left,
           sidestep left, go to the left side, move to the left side, shuffle left, scoot left,
           take a step to the left, step sideways to the left, move sideways to the left,
           shift over to the left, slide left, go a bit more to the left, move leftwards]
    right: [go right, move right, move to the right, go to the right, step to the right,
            shift right, slide to the right, move a bit to the right, go to your right,
            drive right, move over to the right, step right, step aside to the right,
            sidestep to the right, sidestep right, go to the right side, move to the right side,
            shuffle right, scoot right, take a step to the right, step sideways to the right,
            move sideways to the right, shift over to the right, slide right,
            go a bit more to the right, move rightwards]
  turn:     # TurnRobot surfaces (slot name is still "direction")
    left: [turn left, turn to the left, rotate left, turn to your left, spin left,
           rotate to the left, face left, make a left turn, turn a bit left, turn left a bit,
           do a left turn, swing left, swivel left, swivel to the left, pivot left, pivot to the left,
           turn yourself left, turn your body to the left, face to the left, face the left side,
           rotate yourself to the left, turn towards the left, turn leftwards, look to the left,
           turn to the left side, spin to the left]
    right: [turn right, turn to the right, rotate right, turn to your right, spin right,
            rotate to the right, face right, make a right turn, turn a bit right,
            turn right a bit, do a right turn, swing right, swivel right, swivel to the right, pivot right,
            pivot to the right, turn yourself right, turn your body to the right, face to the right,
            face the right side, rotate yourself to the right, turn towards the right,
            turn rightwards, look to the right, turn to the right side, spin to the right]
  other_place: [the canteen, the coffee machine, the cloakroom, the lifts, the stairs, the way out,
                the reception, the ladies room, the mens room, the gents, the car park, the taxi rank,
                the cafeteria, the toilet, the bathroom, the restroom, the parking lot,
                the exit, the elevator, the kitchen, the airport, the train station, my car,
                the cinema, the gym, the bank, the pharmacy down town, the beach, paris,
                the moon, the supermarket downtown, the staff room, the server room,
                the basement, the roof, my hotel, the bus stop, the post office]

room_compose:
  heads:
    retail: [retail, shop, shopping, store, sales, market, supermarket, boutique, checkout,
             smart checkout, self checkout, cashier, till, grocery, mall, commerce, e commerce,
             shopfront, retail store, shop floor, buying, products, fashion, clothes shop,
             sales floor, point of sale, shopping cart, retail robot, shop assistant]
    education: [education, school, classroom, learning, teaching, training, lecture, lecture hall,
                e learning, study, studying, tutoring, university, college, teacher, course,
                lesson, class, lessons, kids learning, learning centre, learning center,
                classroom of tomorrow, smart classroom, teaching assistant, tutor, pupils, students]
    tourism: [tourism, travel, tourist, tourist info, tourist information, holiday, holidays,
              vacation, vacations, trips, trip, trip planning, travel agency, travel desk, booking,
              holiday booking, sightseeing, tour operator, excursions, destinations, travel agent,
              travel planning, tourist office, visitor information, hotel booking, journeys,
              getaway, city guide]
    healthcare: [healthcare, health care, health, medical, medicine, clinic, hospital, doctor,
                 doctors, nurse, nursing, pharmacy, first aid, health lab, wellness, care,
                 patient care, elderly care, therapy, hospital ward, medic, medics, surgery,
                 physio, nursing home, care home, pharmacist, medication, patients, ambulance]
  tails: [department, section, area, lab, demo, stuff, thing, things, one, bit, zone, corner,
          exhibit, room, part, booth, display, dept, stand, space, station, robot, robots,
          project, showroom, place, exhibition, unit, side, wing, showcase, setup]
  composed_share: 0.5        # share of slot draws from the composed words (rest: the list above)

wrappers:
  1: ["could you please {vp}", "would you please {vp}", "could you {vp} please",
      "would you {vp} please", "please could you {vp}", "would you mind {vping}",
      "would you be so kind as to {vp}", "i was wondering if you could {vp}",
      "excuse me could you {vp}", "sorry to bother you but could you {vp}",
      "kindly {vp}", "if it is not too much trouble could you {vp}",
      "could you possibly {vp}", "would it be possible to {vp}", "excuse me would you {vp}",
      "i would really appreciate it if you could {vp}", "could you please {vp} thank you",
      "if you dont mind could you {vp}", "may i ask you to {vp}", "please would you {vp}",
      "could you {vp}", "would you {vp}", "hi could you {vp}", 
      "sorry could you {vp}", "hello would you kindly {vp}",
      "can you {vp} please"]   # please inside a question (scenario.md)
  0: ["can you {vp}", "will you {vp}", "please {vp}", "{vp} please",
      "i want you to {vp}", "i would like you to {vp}", "can u {vp}",
      "are you able to {vp}", "do you think you can {vp}", "ok {vp}",
      "hey can you {vp}", "so can you {vp}", "um can you {vp}", "i need you to {vp}",
      "is it possible to {vp}", "can we {vp}", "so like can u {vp}", "hi can you {vp}",
      "any chance you can {vp}", "i wonder if you can {vp}", "can you maybe {vp}"]
  -1: ["{vp}", "{vp} now", "just {vp} already", "come on {vp}", "{vp} hurry up",
       "you need to {vp}", "you must {vp}", "you have to {vp}", "{vp} right now",
       "hurry up and {vp}", "just {vp}", "{vp} immediately", "{vp} and be quick about it",
       "{vp} already", "i said {vp}", "hey you {vp}", "come on just {vp}",
       "{vp} quickly", "{vp} asap", "i told you to {vp}", "{vp} now please hurry",
       "oi {vp}", "{vp} come on", "just {vp} will you", "{vp} i dont have all day"]

acts:
  TakeToPlace:
    vp_fills: 1
    phrase_fills: 4
    slot: room
    every_surface: ["{room}", "{room} please"]   # (neutral) every slot word, bare
    every_surface_noisy_fraction: 1.0
    every_surface_typos: 1                       # + copies of each bare word with one typo
    typo_words:   # every one-letter slip of these, alone, is that department ("retial", "helthcare")
      retail: [retail, shop, store, shopping]
      education: [education, school, classroom, learning]
      tourism: [tourism, travel, holidays, tourist]
      healthcare: [healthcare, health, medical, clinic]
    vps: ["take me to {room}", "show me {room}", "bring me to {room}", "lead me to {room}",
          "guide me to {room}", "walk me to {room}", "go to {room}", "get me to {room}",
          "accompany me to {room}", "point me to {room}", "show me the way to {room}",
          "take us to {room}", "show us {room}", "head to {room}", "escort me to {room}",
          "take me over to {room}", "walk me over to {room}", "head over to {room}",
          "help me find {room}", "direct me to {room}", "bring us to {room}",
          "take me over to see {room}", "show me where {room} is", "show me the way to get to {room}",
          "get me over to {room}", "lead us to {room}", "guide us to {room}", "bring me over to {room}",
          "show me how {room} works", "let me see {room}", "take me to see {room}",
          "steer me towards {room}", "point me in the direction of {room}", "navigate to {room}"]
    # requests that name no department: TakeToPlace without a room (the flow asks which one)
    roomless_wrapper_fraction: 0.35
    roomless_vps: ["take me to a department", "show me a department", "take me somewhere",
                   "guide me", "show me around", "give me a tour", "lead the way",
                   "take me on a tour", "take me around", "guide me around",
                   "bring me to one of the departments", "show me something",
                   "show me the sights", "give me a guided tour", "show me the lab",
                   "walk me through the lab", "take me through the lab", "show me whats interesting",
                   "take me anywhere interesting", "pick a department for me", "lead on",
                   "show me the highlights", "take me to the next one", "give us a tour",
                   "show us around", "walk us around", "guide me through the exhibits",
                   "take me to your favourite department", "show me the coolest thing here"]
    roomless_phrases:
      1: ["could you guide me please", "i would love a tour please", "could you show me around please",
          "i would like to see a department please", "would you take me somewhere please",
          "could you lead the way please", "i would appreciate a tour thank you"]
      0: ["i want to go somewhere", "i would like a tour", "i want a tour",
          "i want to look around", "can i have a look around", "i want to see something",
          "can we see something", "a guided tour would be nice", "lets have a look around",
          "take me anywhere", "i want to see a department", "can we go somewhere",
          "i want to visit a department", "lets go somewhere", "can you give me a tour",
          "a tour please", "i would like to visit a department", "lets see a department",
          "can you take me somewhere", "any department", "a department",
          "i want to explore", "i would like to explore the lab", "lets explore", "i wanna explore",
          "anything is fine", "any of them", "whichever", "whichever you like", "you choose",
          "you decide", "surprise me", "any one will do", "it doesnt matter which one",
          "i dont mind which", "any department will do", "doesnt matter", "up to you",
          "somewhere interesting", "anywhere", "anywhere is fine", "the lab in general",
          "i just want to look around", "im just browsing", "just looking around",
          "i have some time to look around", "i am new here what should i see first",
          "i am here for the tour", "i came for a tour", "is there a tour", "do you do tours",
          "show me what you got", "where should i start", "i want to see everything",
          "all of them", "lets start the tour", "start the tour", "the tour please"]
      -1: ["just take me somewhere", "lead the way already", "show me something already",
           "tour now", "take me somewhere now", "come on show me around",
           "lead on already", "just pick one", "pick one and go", "just go somewhere"]
    phrases:
      1: ["i would love to see {room} please", "excuse me where is {room} please",
          "i would like to visit {room} if thats ok", "id love to visit {room} thank you",
          "please may i see {room}", "may i visit {room} please",
          "excuse me how do i get to {room} please", "sorry could you tell me where {room} is",
          "i would be grateful if you could show me {room}", "{room} please thank you",
          "could we go to {room} please", "could we visit {room} please",
          "would it be okay to go to {room} next", "i would appreciate seeing {room}",
          "excuse me i am looking for {room}", "sorry which way to {room} please",
          "i would really like to see {room} please", "if possible i would like to see {room}",
          "hello i was hoping to see {room}", "i would love to check out {room} thanks"]
      0: ["i want to go to {room}", "i want to see {room}", "i would like to see {room}",
          "id like to visit {room}", "i would like to go to {room}", "where is {room}",
          "how do i get to {room}", "{room}", "{room} please", "lets go to {room}",
          "i am looking for {room}", "im looking for {room}", "can we go to {room}",
          "i need to go to {room}", "i want to visit {room}", "where can i find {room}",
          "i am interested in {room}", "im interested in {room}", "what about {room}",
          "{room} i guess", "maybe {room}", "{room} sounds good", "i wanna see {room}",
          "lets see {room}", "i think {room}", "the one about {room}", "{room} next",
          "can i see {room}", "id like to check out {room}", "which way is {room}",
          "is there {room} here", "where do i find {room}", "i was looking for {room}",
          "we want to see {room}", "i need {room}", "where is the way to {room}",
          "ive always wanted to see {room}", "i have always wanted to visit {room}",
          "i heard there is {room} here", "i heard you have {room}", "im curious about {room}",
          "i am really curious about {room}", "i want to know more about {room}",
          "i came here for {room}", "we came to see {room}", "im here to see {room}",
          "someone told me to check out {room}",
          "id love to check out {room}", "id like to have a look at {room}", "can we check out {room}",
          "lets check out {room}", "how about {room}", "what about {room} then",
          "i would like to see how {room} works", "i want to see what {room} is about",
          "{room} sounds interesting", "{room} looks interesting", "i am into {room}",
          "is {room} far", "are we near {room}", "where do i go for {room}", "wheres {room}",
          "where r {room}", "um {room} i think", "uh {room} maybe", "so {room} then",
          "i think ill go with {room}", "lets do {room}", "{room} would be good",
          "{room} is what i want to see", "the {room} i guess", "hmm {room}", "{room} lol",
          "{room} first", "first {room}", "{room} then", "can we start with {room}",
          "i work in {room} so i want to see it", "i am a student interested in {room}",
          "my mum works in {room} can i see yours", "we are interested in {room}",
          "is there anything on {room}", "do you have anything about {room}",
          "what is there about {room} can you show me", "how do i find {room}",
          "which direction is {room}", "is {room} this way", "any chance of seeing {room}"]
      -1: ["{room} now", "i said {room}", "{room} and hurry", "{room} come on",
           "i demand to see {room}", "you will take me to {room}", "{room} already",
           "get me to {room} you stupid robot", "where is {room} come on",
           "just tell me where {room} is", "{room} quick", "{room} i said",
           "{room} lets go", "come on {room} lets go", "{room} hurry", "{room} asap",
           "i want {room} now", "{room} move it", "{room} go", "{room} already come on"]
    fixed:   # [text, value, politeness]: everyday needs that name no department
      - [i need a doctor, healthcare, 0]
      - [i need to see a doctor, healthcare, 0]
      - [i feel sick, healthcare, 0]
      - [i want to buy something, retail, 0]
      - [i want to go shopping, retail, 0]
      - [where can i buy stuff, retail, 0]
      - [i want to book a holiday, tourism, 0]
      - [i want to plan a trip, tourism, 0]
      - [i am planning a vacation, tourism, 0]
      - [i want to learn something, education, 0]
      - [i am here for the training, education, 0]
      - [i am here for the course, education, 0]
      - [i would like to learn something, education, 0]
      - [i want to study, education, 0]
      - [where can i take a class, education, 0]
      - [i need a holiday, tourism, 0]
      - [where can i go shopping, retail, 0]
      - [could you help me find a doctor please, healthcare, 1]
      - [could you show me where i can buy something, retail, 1]
      - [find me a doctor now, healthcare, -1]
      - [i cut my finger, healthcare, 0]
      - [i hurt myself, healthcare, 0]
      - [i need some medicine, healthcare, 0]
      - [i am interested in robots in hospitals, healthcare, 0]
      - [how do robots help patients, healthcare, 0]
      - [i am a nurse can i see what you have for nurses, healthcare, 0]
      - [i want to see how robots help doctors, healthcare, 0]
      - [i want to see how robots sell things, retail, 0]
      - [how do robots work in shops, retail, 0]
      - [i am interested in robots in stores, retail, 0]
      - [i need to buy a present, retail, 0]
      - [i want to see the future of shopping, retail, 0]
      - [how do robots teach kids, education, 0]
      - [i am a teacher what do you have for schools, education, 0]
      - [i want to see robots that teach, education, 0]
      - [i am interested in robots in classrooms, education, 0]
      - [i want to see how robots help travellers, tourism, 0]
      - [we are planning our holidays, tourism, 0]
      - [i need to book a trip, tourism, 0]
      - [where can i plan my vacation, tourism, 0]
      - [i am interested in robots for tourists, tourism, 0]

  MoveRobot:
    vp_fills: 8
    phrase_fills: 8
    slot: direction
    entity: direction
    vps: ["{direction}"]
    phrases:   # a bare imperative is impolite (scenario.md), also "move to the left"
      0: ["lets {direction}", "i think you should {direction}", "maybe {direction}",
          "i would like you to {direction} a little", "can you {direction} a bit"]
      -1: ["{direction}", "{direction} a little", "{direction} a bit", "{direction} again"]
    fixed:   # [text, value, politeness]
      - [forward, forward, 0]
      - [ahead, forward, 0]
      - [straight, forward, 0]
      - [a bit forward, forward, 0]
      - [backwards, backward, 0]
      - [back, backward, 0]
      - [a little back, backward, 0]

  TurnRobot:
    vp_fills: 6
    phrase_fills: 6
    slot: direction
    entity: turn
    vps: ["{direction}"]
    phrases:   # a bare imperative is impolite (scenario.md), also "turn right"
      0: ["lets {direction}", "a quarter turn", "can you {direction} a bit",
          "i would like you to {direction}"]
      -1: ["{direction}", "{direction} a little", "now {direction}", "turn"]
    fixed:
      - [left turn, left, 0]
      - [right turn, right, 0]
      - [turn around to the left, left, 0]
      - [turn your head and body right, right, 0]

  Greeting:
    noisy_fraction: 2.0
    phrases:
      1: ["good morning", "good afternoon", "good evening", "hello nice to meet you",
          "hi nice to meet you", "hello how are you", "hi how are you", "hello pepper how are you",
          "good morning pepper", "hello there nice to meet you", "greetings",
          "hi pepper nice to meet you", "hello how are you doing today", "pleased to meet you",
          "good day to you"]
      0: ["hello", "hi", "hey", "hi there", "hello there", "hey there", "hello pepper",
          "hi pepper", "hey pepper", "hello robot", "hi robot", "howdy", "hiya", "hey hi",
          "whats up", "hows it going", "sup", "helo", "hellooo", "hey how is it going",
          "hi hi", "hello again", "morning", "evening", "hey whats up pepper",
          "heyy", "hiii", "hey hey", "hey how are you",
          "hi there pepper", "hello hello", "hey robot", "hello is anyone there", "good morning robot"]
      -1: ["yo", "hey you", "oi robot", "yo robot", "hey you there", "oi", "oi you",
           "hey robot wake up", "yo pepper"]

  Thanking:
    noisy_fraction: 2.0
    phrases:
      1: ["thank you", "thank you very much", "thanks", "thanks a lot", "many thanks",
          "thank you so much", "thx", "ty", "thanks so much", "thank u", "much appreciated",
          "cheers", "thanks pepper", "thank you pepper", "that was great thank you",
          "thanks for the tour", "thank you for showing me", "thanks a bunch", "great thanks",
          "thanks that was helpful", "i appreciate it", "thank you kindly",
          "that was very helpful thank you", "thanks for your help", "thank you for your help",
          "nice thanks", "awesome thanks", "thanks a million", "tysm", "thnx", "thanx",
          "thanks so much that was great", "thank you that was really interesting",
          "thanks pepper you are a star", "you have been very helpful thanks", "thanks a ton"]
      0: ["ok that was useful", "that was nice", "great job", "good job", "well done",
          "that was interesting", "cool that was cool", "ok thanks", "thanks i guess",
          "ok thank you", "alright thanks"]
      -1: ["ok whatever thanks", "yeah thanks i suppose", "gee thanks",
           "thanks for wasting my time", "thanks i guess whatever", "yeah yeah thanks"]

  Goodbye:
    noisy_fraction: 2.0
    phrases:
      1: ["have a nice day", "have a good day", "goodbye and thank you", "it was nice meeting you",
          "bye thank you", "take care", "see you later thanks", "have a lovely day bye",
          "nice to meet you bye", "thanks bye", "thats all thank you goodbye",
          "thats all for today thanks a lot bye", "that is everything thank you have a nice day",
          "thats all thanks see you", "thats it thank you bye", "thats all for me thanks goodbye",
          "i am done thank you very much bye", "that was everything many thanks goodbye"]
      0: ["bye", "bye see you", "goodbye", "see you later", "see you", "see ya", "bye bye",
          "farewell", "catch you later", "later", "i have to go", "i have to leave now",
          "im leaving", "i am leaving now", "good night", "cya", "bye pepper", "goodbye pepper",
          "see you around", "i am off", "im off now", "so long", "i gotta go", "bye for now",
          "until next time", "see you soon", "ok bye", "alright bye", "i must go now",
          "see you next time",
          "gotta go bye", "time to go bye", "ok i am leaving bye", "bye for now robot",
          "thats all bye", "thats all for today bye", "ok thats it bye", "thats it for me see you",
          "thats everything goodbye", "i think thats all see you later", "that is all for now goodbye",
          "thats all for me", "thats all for today", "thats all see you", "we are done here bye",
          "ok im done bye", "im done see you", "all done bye", "thats it goodbye",
          "that was all i wanted bye", "ok thats all from me", "nothing more bye", "ok we are finished bye"]
      -1: ["bye already", "im out", "later loser", "whatever bye", "i am done here bye",
           "im outta here", "bye robot whatever"]

  Accept:
    noisy_fraction: 2.0
    phrases:
      1: ["yes please", "yes i would like to visit", "yes i would love to", "that would be great",
          "that would be lovely thank you", "yes thank you", "sure thanks", "yes please lead the way",
          "i would love that", "yes that would be nice", "id love to", "with pleasure",
          "yes id like that very much", "sure that would be great thank you",
          "yes please take me there", "oh yes please", "yes i would like that",
          "that sounds lovely thanks", "lovely yes please",
          "yes that sounds great thanks", "oh that would be nice thank you", "wonderful yes",
          "yes please that would be great", "i would love that thanks a lot", "gladly",
          "yes thats very kind of you", "sure if you dont mind", "yes if its no trouble",
          "absolutely thank you", "certainly thank you", "definitely thanks", "sure thing thank you",
          "yes please thanks a lot", "ok yes thank you", "great yes thanks", "yes gladly thank you"]
      0: ["yes", "yeah", "yep", "yup", "sure", "ok", "okay", "alright", "of course", "sounds good",
          "why not", "lets go", "lets do it", "absolutely", "definitely", "sure thing", "ya",
          "yes lets go", "ok lets go", "yes i want to", "i want to", "fine", "go on then",
          "good idea", "ok sure", "yes sure", "yeah sure", "yes i do", "i do", "correct",
          "right lets go", "yes i want to see it", "ok take me there", "yes show me",
          "i would like to visit", "yes i would", "sounds great", "perfect", "great lets go",
          "yeah why not", "okey", "yess", "k", "kk", "yes lets see it", "yes next one",
          "ok the next one", "yes that one", "sure lets see it", "let us go",
          "yeah lets go", "ok cool", "sure why not", "yeah that works", "works for me",
          "ok sounds good", "yes i would like to see it", 
          "yes i want to go there", "go for it", "ok then", "alright then", "yep", "yeah go on",
          "i guess so", "sure go ahead", "yes please go", "uh yeah sure", "mhm", "uh huh"]
      -1: ["yeah whatever", "fine whatever", "yes hurry up", "yes just go", "yeah yeah go",
           "yes already", "ok fine just go", "yes obviously", "yes come on",
           "fine lets get it over with", "yes go already", "ok ok go", "yeah yeah hurry up"]

  Reject:
    noisy_fraction: 2.0
    phrases:
      1: ["no thanks", "no thank you", "no thanks i am fine", "thats ok thank you",
          "not right now thank you", "no thank you i am good", "i am fine thanks",
          "im good thanks", "no but thank you", "thanks but no thanks", "maybe another time thanks",
          "i would rather not thank you", "no thank you that is all", "not today thank you",
          "i think i have seen enough thank you"]
      0: ["no", "nope", "nah", "not really", "i dont want to", "i do not want to", "maybe later",
          "not now", "no i am good", "im good", "i am good", "i'll pass", "ill pass",
          "no i am done", "im done", "i have seen enough", "thats enough", "that is all",
          "no more", "not interested", "i am not interested", "no i dont", "no way", "negative",
          "no not that one", "i dont think so", "no i want to stop the tour", "not this time",
          "no lets not", "no i dont want to see it", "skip it", "no i prefer not",
          "i would rather not", "no i have to go", "nothing else", "thats all", "no nothing",
          "no more places", "enough for today", "no that is enough", "nop", "noo",
          "i dont want to see it", "i dont want to go there", "no i dont want to visit it",
          "no i would rather leave", "not that one", "no skip it", "nah im fine", "nah thanks"]
      -1: ["no leave me alone", "no go away", "no obviously not", "no stop asking",
           "no and stop bothering me", "nope not interested at all", "hell no",
           "no shut up", "no never"]

  AbortRobot:
    wrapper_fraction: 0.3
    noisy_fraction: 1.0
    vps: ["stop", "wait", "stop moving", "hold on", "halt", "freeze", "stop here",
          "stop right there", "wait a second", "wait a moment", "hang on", "be careful",
          "watch out", "slow down and stop", "stop the robot", "dont move", "stay where you are",
          "stay here", "pause", "hold it"]
    phrases:
      0: ["stop", "wait", "careful", "be careful", "watch out", "stop stop", "wait wait",
          "hold on", "whoa", "woah stop", "stop please", "emergency stop", "abort",
          "cancel", "cancel that", "stop there is someone", "stop there is an obstacle",
          "stop you are going to hit something", "mind the people", "look out", "stopp",
          "stahp", "wait up", "hold up", "wait for me", "not so fast", "stop going",
          "dont go", "stop the navigation", "cancel the tour", "careful there is a wall",
          "hold on a sec", "wait a sec", "give me a second", "one moment", "just a moment",
          "hang on a minute", "hold on i lost my friend",
          "wait i need to tie my shoe", "please wait for my kids", "stop for a moment",
          "can you wait", "wait up please", "hold on wait", "stop moving please",
          "stop here please", "pause for a second", 
          "careful theres a table", "watch out theres a person", "careful you will hit the box",
          "mind the chair", "careful someone is there", "look out there is a child",
          "watch out for the door", "careful you are too close", "wait there is something in the way"]
      -1: ["stop it", "stop now", "just stop", "stop already", "stop right now",
           "i said stop", "stop you idiot", "wait damn it", "stop stop stop now",
           "freeze now", "halt immediately", "stop that right now"]

  ListPlaces:
    wrapper_fraction: 0.4
    noisy_fraction: 1.0
    vps: ["tell me what you can show me", "tell me what there is to see",
          "list the departments", "list the places", "tell me the places i can visit",
          "show me the options", "tell me the departments", "name the departments",
          "tell me what is here", "list what you have", "tell me which rooms there are",
          "give me the list of departments", "show me what there is"]
    phrases:
      1: ["what can you show me please", "could you tell me what i can visit",
          "excuse me what can i see here", "excuse me what is there to see", "sorry what is in here",
          "excuse me which departments are here", "excuse me what do you have here",
          "may i ask what there is to see", "excuse me what places are there",
          "would you mind telling me which departments there are",
          "please could you tell me what i can see here",
          "could you tell me where you can take me", "excuse me where are you able to take me",
          "may i ask where you can bring me", "would you tell me which places you can show me please"]
      0: ["what can you show me", "what is there to see", "which departments are there",
          "what places can i visit", "what rooms are here",
          "what do you have here", "what is in this lab", "what are the options",
          "what departments do you have", "what can i see here", "what is there",
          "where can i go", "what can i visit", "which places can you show me",
          "what places are there", "what departments are here", "what do you offer",
          "what are my choices", "what can we see", "what is available", "which rooms can i see",
          "what areas are there", "what else is there", "what else can you show me",
          "where else can we go", "any other places", "what is left to see",
          "what can you do", "what do you do", "how many departments are there",
          "what sections are there", "i dont know what is there", "options please",
          "whats in here", "what is in this place", "what have you got", "what do you have to show",
          "give me an overview", "what is in this building", "what departments can i see",
          "which places are there", "what can i look at", "what is worth seeing",
          "what are the choices", "list the places please", "what is on offer",
          "which areas can i visit", "what is there to do here", "what are the exhibits",
          "what are the departments", "what exhibits are there", "tell me more about this place",
          "where can you take me", "where could we go", "where can you bring me",
          "where are you able to take me", "which places can you take me to",
          "where do you usually take people", "what places do you go to",
          "which departments can you bring me to", "where can you guide me", "what places do you know",
          "where are you allowed to go", "which rooms do you know", "where do you go",
          "where can we go from here", "what places can you show me", "where all can you go",
          "which departments do you guide people to", "what are my options for a visit"]
      -1: ["just tell me what is here", "what is here come on", "list them now",
           "tell me what you got", "what do you even have"]

  OutOfScope:
    gibberish: 150            # random-letter pseudo-words (seeded): unknown words are not a request
    # mentions: talk ABOUT a department (questions, remarks, opinions, news) is not a request to go
    # there (no imperative, no question about going or being shown, no wish to go): OutOfScope.
    # {room} is filled with a room word (mention_fills per sentence) but the example has no slot.
    mention_fills: 5
    mentions:
      0: ["who works in {room}", "how many engineers are there in {room}", "who leads {room}",
          "is {room} run by a professor", "my uncle is a manager at {room}",
          "my neighbour used to have a job in {room}", "i have a friend in {room}",
          "do you know anyone from {room}", "who pays for {room}", "is {room} a commercial project",
          "how much money went into {room}", "is {room} sponsored by a company",
          "does {room} earn any money", "when was {room} built", "how old is {room}",
          "when did {room} open", "is {room} new", "is {room} closed on sundays",
          "what time does {room} close", "is {room} busy at the moment", "what does {room} work on",
          "what is {room} researching these days", "what projects does {room} run",
          "does {room} collaborate with industry", "what kind of robots does {room} use",
          "are the robots in {room} smarter than you", "does {room} use machine learning",
          "can i do a phd in {room}", "is {room} looking for volunteers",
          "can students do a project with {room}", "does {room} offer summer jobs",
          "{room} was the best part of my visit", "i really liked {room}", "{room} is impressive",
          "i enjoyed {room} a lot", "{room} seems really clever", "i was in {room} this morning",
          "we saw {room} on our last visit", "i have been to {room} before", "i just came from {room}",
          "we already visited {room}", "i saw {room} on the news", "i read about {room} online",
          "someone posted a video of {room}", "{room} was on tv", "my sister works in {room}",
          "my dad runs {room} at his company", "is {room} bigger than the others",
          "is {room} the most popular one", "are there chairs in {room}",
          "is photography allowed in {room}", "can kids touch things in {room}",
          "does {room} have a website", "is there a leaflet about {room}",
          "what languages does {room} speak", "how many robots are in {room}",
          "is {room} connected to a hospital or a company", "who designed {room}",
          "the robot in {room} waved at me", "{room} was a bit loud", "i liked the lights in {room}",
          "what happens to the data in {room}", "is {room} safe for children",
          "the people in {room} were friendly", "i think {room} needs more signs",
          "how long does {room} take to see", "{room} reminds me of my old job",
          "did you help build {room}", "do you ever go to {room} on your own",
          "what is the story behind {room}", "why is {room} part of this lab",
          "is {room} only a prototype", "will {room} be open next year",
          "is {room} the same as the one at the fair", "i used to study {room}",
          "we have something like {room} at home", "does {room} work with real customers",
          "how many visitors does {room} get", "what prize did {room} win",
          "{room} has nice posters", "my wife would like {room}", "so {room} is about robots too"]
      1: ["could you tell me who founded {room}", "would you know when {room} started",
          "excuse me is {room} funded by the government", "sorry do you know who runs {room}",
          "i was wondering whether {room} is open to the public",
          "would you mind telling me what {room} studies",
          "excuse me does {room} take on students", "could you please tell me how big {room} is",
          "may i ask who is responsible for {room}", "sorry to bother you but does {room} hire people",
          "if you dont mind me asking how old is {room}", "would you be so kind as to tell me about {room}",
          "excuse me what kind of work does {room} do", "could you explain what {room} is for",
          "thank you {room} was really lovely", "kindly tell me who built {room}",
          "i would be grateful to know who works in {room}", "excuse me i loved {room}"]
      -1: ["{room} is a joke", "nobody cares about {room}", "{room} is so boring", "what a waste {room} is",
           "{room} is rubbish", "i hate {room}", "{room} sucks", "who even needs {room}",
           "tell me who founded {room}", "explain {room} to me", "describe {room}",
           "tell me about {room} now", "{room} is pointless", "ugh {room} again",
           "{room} is the worst thing here", "stop talking about {room}", "i could not care less about {room}",
           "{room} looks cheap", "what a stupid idea {room} is", "just tell me who paid for {room}"]
    wrapper_fraction: 0.3
    vp_fills: 2
    vps: ["take me to {other_place}", "show me {other_place}", "bring me to {other_place}",
          "lead me to {other_place}", "guide me to {other_place}", "tell me a joke",
          "make me a coffee", "clean the floor", "sing a song", "dance for me",
          "tell me the weather", "order a pizza", "call a taxi", "play some music",
          "open the door", "turn on the lights", "book me a flight", "carry my bag",
          "charge my phone", "send an email", "buy me lunch", "tell me a story",
          "cook dinner", "do my homework", "find my keys", "call my mom",
          "fetch me a drink", "vacuum the carpet", "wash the dishes", "print this document",
          "dance", "jump", "sing", "tell me about yourself", "explain quantum physics",
          "solve this equation", "play a game with me", "tell me the time", "make me laugh",
          "take a picture of me", "cook me something", "water the plants", "walk my dog"]
    phrases:
      na: ["what is the weather like", "is it going to rain today", "how hot is it outside",
           "what time is it", "what day is it today", "how old are you", "what is your name",
           "who made you", "are you a robot", "do you like pizza", "what is for lunch",
           "where can i get food", "i am hungry", "i am thirsty", "where is the toilet",
           "where is the bathroom", "where is the cafeteria", "how do i get to the airport",
           "where is the parking lot", "where is the exit", "how do i get to the train station",
           "is there a restaurant nearby", "what is two plus two", "who won the game yesterday",
           "what is the capital of france", "tell me the news", "what is the meaning of life",
           "do you love me", "are you married", "can you fly", "can you swim",
           "how much does this cost", "what is the wifi password", "my phone is broken",
           "i lost my wallet", "the printer is not working", "asdf qwerty", "blah blah blah",
           "lorem ipsum dolor", "xyz abc", "hmmm", "um", "uh", "banana", "purple elephant",
           "the cat sat on the mat", "my favourite colour is blue", "i like trains",
           "it is raining", "the sky is blue", "where is the nearest atm",
           "can you recommend a good restaurant", "what movies are on tonight",
           "how far is the moon", "who is the president", "what is your favourite food",
           "do you dream", "are you alive", "can you cook", "set an alarm for seven",
           "remind me to call john", "what is the stock price of apple",
           "translate hello into french", "how do you spell necessary", "roll a dice",
           "flip a coin", "what is bitcoin", "where is the elevator", "where is the kitchen",
           "i need a taxi", "when does the building close", "who is your boss",
           "what is the best football team", "how tall are you", "do you have feelings",
           "can i charge my phone here", "where can i smoke", "is there a pharmacy nearby",
           "what is the temperature", "will it snow tomorrow", "qwertyuiop", "jfjfjf kdkd",
           "aaaaaa", "ok google", "alexa play music", "siri what time is it",
           "can you vacuum", "the meeting is at noon", "i had pasta for lunch",
           "my dog is called max", "where did i park my car", "what is the population of china",
           "how do i reset my password", "is the coffee machine working", "nothing", "test test",
           "one two three", "la la la", "can you do a backflip", "what is love",
           "where is professor smith office", "where is room 101", "i want a sandwich",
           "i want to eat", "i want to sleep", "i want to go home",
           "who are you", "where are you from", "what are you", "do you like music", "are you happy",
           "where do you live", "what is your favourite colour", "do you have a family",
           "what languages do you speak", "what is your job", "are you a boy or a girl",
           "my brother is sick at home", "the plant is dying", "my neighbour is a doctor",
           "i used to work in a shop", "my daughter goes to school", "i went on holiday last year",
           "what is the time", "whats the date today", "how is the weather", "what is new",
           "can you hear me", "are you listening", "is this thing on", "hello world program",
           "where can i get a coffee nearby", "is there a bar around here", "where can i print",
           "whats your favourite movie", "what is your age", "whats your phone number",
           "what is the name of this building", "whats the time", "what a lovely morning",
           "nice weather today", "its cold in here", "i love this city", "what is this robot made of",
          "what a nice day", "lovely weather", "what a day", "nice day isnt it", "such a sunny day",
          "where can i get a coffee", "i need a coffee", "can you get me some water",
          "where can i charge my phone", "my battery is dead", "do you have a charger",
          "where are the toilets", "i need the loo", "where is the ladies room", "i need to pee",
          "how do i get out of here", "where is the way out", "which way to the exit",
          "where is the reception", "where can i leave my coat", "where are the stairs",
          "are you single", "do you have a girlfriend", "lol you are so dumb", "you are stupid",
          "whats the score", "who won the match", "what is the news today",
          "where can i buy a ticket", "can you book me a table", "i want a pizza",
          "can you take a photo of us", "take a selfie with me", "can you sing",
          "can you dance", "do you like your job", "how much do you cost", "who built you",
          "what is your battery level", "can i touch you", "what os do you run", "haha",
          "lol", "ok cool whatever", "hmm interesting", "i see", "oh really", "mmm", "huh",
          "where can i park my bike", "is there a bus to the city", "when is the next train",
          "is the cafe open", "where can i get lunch", "can i smoke here",
          "i wonder what time it is", "i am waiting for my friend", "my friend is late"]
      # personal questions and remarks to the robot: not a greeting, not a request
      0: ["do you like being a robot", "what do you do all day", "do you get bored", "who programmed you",
          "do you sleep at night", "are you a man or a woman", "how much do you weigh",
          "do you have a name", "how long have you worked here", "do you get paid", "are you smart",
          "are you happy here", "can you think", "do you have friends", "where were you made",
          "how many languages can you speak", "do you like people", "are you real",
          "how do you charge", "do you have a brain", "what is your favourite department",
          "do you ever get tired", "are you a girl", "how old is this robot", "what model are you",
          "do you have a camera", "can you see me", "do you remember me", "whats your name",
          "what are you called", "are you a pepper robot", "how fast can you go",
          "you are cute", "you look funny", "i like your eyes", "you are taller than i thought"]
      1: ["may i ask how old you are", "could you tell me a bit about yourself",
          "would you tell me your name please", "excuse me are you a robot",
          "sorry may i ask who made you", "could you please tell me what you are",
          "if you dont mind me asking do you have feelings", "would you mind telling me how you work"]
      -1: ["you are ugly", "you look stupid", "you are a useless machine", "what are you even for",
           "you are so slow", "shut up robot", "you are annoying", "go away robot",
           "you are kind of creepy", "dumb robot"]

noise:
  fillers: [um, uh, like, erm, hmm, so, well, ok so, uhm, er]
  filler_rate: 0.5          # chance a noisy copy gets a filler (start or middle)
  textspeak:                # word -> replacements used in noisy copies
    please: [pls, plz, pleas]
    you: [u, ya]
    thanks: [thx, thanx]
    are: [r]
    okay: [ok, k]
    to: ["2"]
    your: [ur]
    the: [da, teh]
    because: [cuz]
    want: [wanna]
    going: [gonna]
  textspeak_rate: 0.5
  prefixes: [hi, hello, hey, hello pepper, hi pepper, hey there, excuse me, ok, alright, right,
             okay pepper, so, so um, ok so like, um so, hi there, well, right so, hmm ok, oh,
             hey pepper, hello there, ok so, alright so, so yeah]
  prefix_rate: 0.3          # noisy copies of request acts that open with a greeting or "ok"
  suffixes: [lol, haha, i think, if you can, ok, i guess, then, maybe, for me, right, real quick]
  suffix_rate: 0.2          # noisy copies of request acts that trail off (neutral words only)
  prefix_acts: [TakeToPlace, MoveRobot, TurnRobot, ListPlaces, OutOfScope]
  typo_rate: 0.5            # chance a noisy copy gets one typo (swap / drop / double a letter)
